# issue 12: enum members that differ only in case
file: inputs.yaml
replace: 'flight: 4}'
with: 'flight: 4, FLIGHT: 5}'
expect: 'spec/inputs.yaml:{line}:7: signals.takeoff_state.values.FLIGHT: becomes the C name LANDD_TAKEOFF_STATE_FLIGHT, as signals.takeoff_state.values.flight (line {line}) does: rename one of them'
