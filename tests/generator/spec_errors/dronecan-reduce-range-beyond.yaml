file: dronecan.yaml
replace: "thrust: {field: cmd, reduce: mean,"
with: "thrust: {field: cmd, reduce: mean, range: [0, 20],"
expect: "spec/dronecan.yaml:{line}:49: inputs.esc_command.signals.thrust.range: expected [first, last] element indexes within 0..19, got [0, 20]"
