file: dronecan.yaml
replace: "    group: distance\n"
with: "    group: distance\n    source_node: 128\n"
expect: "spec/dronecan.yaml:{line}:18: inputs.rangefinder.source_node: expected an integer 1..127, got 128"
