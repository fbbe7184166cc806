file: dronecan.yaml
replace: "landed: state.landed"
with: "landed: state.land"
expect: "spec/dronecan.yaml:{line}:15: outputs.land_state.fields.landed: unknown state 'land' (spec/landd.yaml: ground_contact, maybe_landed, landed, freefall, in_ground_effect, disarm_request)"
