file: params.yaml
replace: |2
    MPC_USE_HTE:
      type: bool
with: |2
    MPC_USE_HTE:
      type: boolean
expect: 'spec/params.yaml:{line}:11: parameters.MPC_USE_HTE.type: expected float, int or bool, got ''boolean'''
