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
      type: bool
      unit: ""
      default: 1
      min: 0
      max: 2
expect: 'spec/params.yaml:{line}:10: parameters.MPC_USE_HTE.max: a bool parameter has min 0 and max 1'
