file: params.yaml
replace: |2
    LNDMC_TRIG_TIME:
      type: float
      unit: s
with: |2
    LNDMC_TRIG_TIME:
      type: float
      unit: s
      unit: s
expect: 'spec/params.yaml:{line}:5: unit: duplicate key (first at line {line-1})'
