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
      min: -16777218
      max: 1
expect: 'spec/params.yaml:{line+3}:10: parameters.MPC_USE_HTE.min: -16777218 is beyond 2^24 = 16777216: parameters are float32 on the node and on the bus, which hold whole numbers exactly only up to there'
