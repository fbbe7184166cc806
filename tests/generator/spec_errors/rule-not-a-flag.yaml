file: params.yaml
replace: 'check: MPC_THR_MIN < MPC_THR_HOVER'
with: 'check: MPC_THR_MIN + MPC_THR_HOVER'
expect: 'spec/params.yaml:{line}:24: rules[1].check: a rule needs a flag, got a number'
