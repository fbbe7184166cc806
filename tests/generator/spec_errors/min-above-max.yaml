file: params.yaml
replace: |2-
      min: 0.1
      max: 10.0
      description: Total
with: |2-
      min: 11.0
      max: 10.0
      description: Total
expect: 'spec/params.yaml:{line}:10: parameters.LNDMC_TRIG_TIME.min: min 11 is above max 10'
