# issue 12: rule reads ok
file: params.yaml
replace: 'check: MPC_LAND_CRWL > LNDMC_Z_VEL_MAX'
with: 'check: ok(MPC_LAND_CRWL)'
expect: 'spec/params.yaml:{line}:12: rules[0].check: ok() reads inputs or elements; a rule reads parameters only'
