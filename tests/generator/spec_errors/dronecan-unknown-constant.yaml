file: dronecan.yaml
replace: "armed: {field: status, in: [STATUS_FULLY_ARMED]}"
with: "armed: {field: status, in: [STATUS_ARMED]}"
expect: "spec/dronecan.yaml:{line}:35: inputs.arming.signals.armed.in: expected integers or constants of uavcan.equipment.safety.ArmingStatus (STATUS_DISARMED, STATUS_FULLY_ARMED), got 'STATUS_ARMED'"
