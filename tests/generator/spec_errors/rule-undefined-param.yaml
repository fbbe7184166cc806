file: params.yaml
replace: 'check: MPC_THR_MIN < MPC_THR_HOVER'
with: 'check: MPC_THR_MINN < MPC_THR_HOVER'
expect: 'spec/params.yaml:{line}:12: rules[1].check: undefined name ''MPC_THR_MINN'''
