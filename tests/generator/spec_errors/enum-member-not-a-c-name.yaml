# issue 12: enum member not a c name
file: inputs.yaml
replace: 'flight: 4}'
with: 'flight: 4, in air: 5}'
expect: 'spec/inputs.yaml:{line}:118: groups.vehicle_status.signals.takeoff_state.values.in\x20air: member names are C names of at most 40 characters'
