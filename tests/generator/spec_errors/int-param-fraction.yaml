file: params.yaml
replace: |2
    MPC_USE_HTE:
      type: bool
      unit: ""
      default: 1
with: |2
    MPC_USE_HTE:
      type: int
      unit: ""
      default: 0.5
expect: 'spec/params.yaml:{line+2}:14: parameters.MPC_USE_HTE.default: a int parameter needs whole numbers'
