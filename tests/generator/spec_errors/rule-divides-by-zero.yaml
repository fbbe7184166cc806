# issue 12: rule divides by zero
file: params.yaml
replace: 'check: MPC_LAND_CRWL > LNDMC_Z_VEL_MAX'
with: 'check: MPC_LAND_CRWL / 0 > LNDMC_Z_VEL_MAX'
expect: 'spec/params.yaml:{line}:28: rules[0].check: divides by zero (the divisor is always 0)'
