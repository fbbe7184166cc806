# issue 12: a group named like another group's _COUNT macro
file: inputs.yaml
replace: 'groups:

  '
with: "groups:\n  vehicle_status_count:\n    timeout: 1\n    signals:\n      extra_flag: {type: bool}\n"
expect: 'spec/inputs.yaml:{vs}:3: groups.vehicle_status: becomes the C name LANDD_GROUP_VEHICLE_STATUS_COUNT, as groups.vehicle_status_count (line {line}) does: rename one of them'
lines:
  vs: '  vehicle_status:

    '
