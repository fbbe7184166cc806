file: dronecan.yaml
replace: "dist_bottom_valid: {field: reading_type, in: [READING_TYPE_VALID_RANGE]}"
with: "dist_bottom_valid: {field: range}"
expect: "spec/dronecan.yaml:{line}:34: inputs.rangefinder.signals.dist_bottom_valid.field: range is saturated float16, the signal is bool: bind a bool field or say which values are true (in: [...])"
