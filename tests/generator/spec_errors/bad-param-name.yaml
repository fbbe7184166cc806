file: params.yaml
replace: |2
    LNDMC_ROT_MAX:
with: |2
    lndmc_rot_max:
expect: 'spec/params.yaml:{line}:3: parameters.lndmc_rot_max: parameter names are upper-case C names (PX4 style)'
