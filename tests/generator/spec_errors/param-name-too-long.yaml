# issue 12: param name too long
file: params.yaml
replace: '  LNDMC_TRIG_TIME:

  '
with: '  LNDMC_TRIG_TIME_S:

  '
expect: 'spec/params.yaml:{line}:3: parameters.LNDMC_TRIG_TIME_S: 17 characters; MAVLink and QGC carry at most 16, a longer name could be saved but not loaded again'
