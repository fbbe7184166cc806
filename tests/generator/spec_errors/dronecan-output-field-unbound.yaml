file: dronecan.yaml
replace: "      disarm_waits: node.disarm_waits\n"
with: ""
expect: "spec/dronecan.yaml:{line-8}:7: outputs.land_state.fields.disarm_waits: missing source for this DSDL field"
