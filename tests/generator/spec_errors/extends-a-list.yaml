# issue 12: extends a list
file: vehicles/fw.yaml
replace: 'extends: common

  '
with: 'extends: [common]

  '
expect: 'spec/vehicles/fw.yaml:{line}:10: extends: expected a vehicle name, got a list'
