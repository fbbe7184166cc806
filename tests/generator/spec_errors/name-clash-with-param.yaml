file: vehicles/mc.yaml
replace: '  HTE_RECENT_TIME:'
with: '  MPC_THR_MIN:'
expect: 'spec/vehicles/mc.yaml:{line}:3: constants.MPC_THR_MIN: duplicate name (already a param)'
