file: dronecan.yaml
replace: "thrust: {field: cmd, reduce: mean, scale: 0.00012208521548040532}"
with: "thrust: {field: cmd, scale: 0.00012208521548040532}"
expect: "spec/dronecan.yaml:{line}:23: inputs.esc_command.signals.thrust.field: cmd is an array (saturated int14[<=20]): give an element (cmd[0]) or reduce: mean, min or max"
