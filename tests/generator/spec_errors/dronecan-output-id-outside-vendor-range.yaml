file: dronecan.yaml
replace: "    type: landd.DisarmRequest\n"
with: "    type: landd.DisarmRequest\n    type_id: 1100\n"
expect: "spec/dronecan.yaml:{line}:14: outputs.disarm.type_id: expected an integer 20000..21999, got 1100"
