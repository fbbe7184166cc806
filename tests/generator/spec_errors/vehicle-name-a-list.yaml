# issue 12: vehicle name a list
file: vehicles/fw.yaml
replace: 'vehicle: fw

  '
with: 'vehicle: [fw]

  '
expect: 'spec/vehicles/fw.yaml:{line}:10: vehicle: expected a lower-case C name, got a list'
