# issue 12: dwell zero by zero
file: vehicles/common.yaml
replace: 'rise: COM_DISARM_LAND

  '
with: 'rise: 0/0

  '
expect: 'spec/vehicles/common.yaml:{line}:13: elements.disarm_request.rise: divides by zero (the divisor is always 0)'
