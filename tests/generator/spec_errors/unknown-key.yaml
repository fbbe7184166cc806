file: params.yaml
replace: |2
    LNDMC_TRIG_TIME:
      type: float
      unit: s
with: |2
    LNDMC_TRIG_TIME:
      type: float
      defualt: 1.0
      unit: s
expect: 'spec/params.yaml:{line}:5: parameters.LNDMC_TRIG_TIME.defualt: unknown key ''defualt'', did you mean ''default''?'
