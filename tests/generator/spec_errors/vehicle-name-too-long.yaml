# issue 12: vehicle name too long
file: vehicles/fw.yaml
replace: 'vehicle: fw

  '
with: 'vehicle: fixed_wing_with_a_very_long_name

  '
expect: 'spec/vehicles/fw.yaml:{line}:10: vehicle: at most 24 characters, got 32'
