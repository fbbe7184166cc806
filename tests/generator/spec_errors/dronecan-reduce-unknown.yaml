file: dronecan.yaml
replace: "thrust: {field: cmd, reduce: mean,"
with: "thrust: {field: cmd, reduce: median,"
expect: "spec/dronecan.yaml:{line}:36: inputs.esc_command.signals.thrust.reduce: expected one of mean, min, max, got 'median'"
