file: params.yaml
replace: |2
    MPC_USE_HTE:
      type: bool
      unit: ""
      default: 1
      min: 0
      max: 1
with: |2
    MPC_USE_HTE:
      type: int
      unit: ""
      default: 1
      min: -0.5
      max: 1
expect: 'spec/params.yaml:{line+3}:10: parameters.MPC_USE_HTE.min: a int parameter needs whole numbers'
