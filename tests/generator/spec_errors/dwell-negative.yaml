# issue 12: dwell negative
file: vehicles/common.yaml
replace: 'rise: COM_DISARM_LAND

  '
with: 'rise: -COM_DISARM_LAND

  '
expect: 'spec/vehicles/common.yaml:{line}:11: elements.disarm_request.rise: a dwell time in [0, 3600] s, got -2 for the default parameters'
