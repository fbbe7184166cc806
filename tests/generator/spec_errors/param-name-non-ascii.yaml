# issue 12: param name non ascii
file: params.yaml
replace: '  LNDMC_TRIG_TIME:

  '
with: '  LNDMC_TRIG_TIMÉ:

  '
expect: 'spec/params.yaml:{line}:3: parameters.LNDMC_TRIG_TIMÉ: parameter names are upper-case C names (PX4 style)'
