file: dronecan.yaml
replace: "armed: {field: status, in: [STATUS_FULLY_ARMED]}"
with: "arm: {field: status, in: [STATUS_FULLY_ARMED]}"
expect: "spec/dronecan.yaml:{line}:7: inputs.arming.signals.arm: group vehicle_status has no signal 'arm' (signals: armed, climb_rate_control, vz_setpoint, vz_setpoint_valid, takeoff_state, vehicle_type, in_transition, airspeed, airspeed_valid)"
