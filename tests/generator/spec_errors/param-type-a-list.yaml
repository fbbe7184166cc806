# issue 12: param type a list
file: params.yaml
replace: "LNDMC_TRIG_TIME:\n    type: float\n"
with: "LNDMC_TRIG_TIME:\n    type: [float]\n"
expect: 'spec/params.yaml:{line}:11: parameters.LNDMC_TRIG_TIME.type: expected float, int or bool, got a list'
