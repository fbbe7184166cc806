file: params.yaml
replace: |2-
      default: 1.0
      min: 0.1
      max: 10.0
      description: Total
with: |2-
      default: 20.0
      min: 0.1
      max: 10.0
      description: Total
expect: 'spec/params.yaml:{line}:14: parameters.LNDMC_TRIG_TIME.default: expected a value in [0.1, 10], got 20'
