# issue 12: text breaks a comment in a number field
file: vehicles/mc.yaml
replace: 'WIDEN_FACTOR:          {value: 2.5,'
with: 'WIDEN_FACTOR:          {value: "*/ 2.5",'
expect: 'spec/vehicles/mc.yaml:{line}:34: constants.WIDEN_FACTOR.value: expected a number, got ''*/ 2.5'''
