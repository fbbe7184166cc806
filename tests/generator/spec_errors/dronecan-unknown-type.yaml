file: dronecan.yaml
replace: "type: uavcan.equipment.range_sensor.Measurement"
with: "type: uavcan.equipment.range_sensor.Measurment"
expect: "spec/dronecan.yaml:{line}:11: inputs.rangefinder.type: unknown DroneCAN type 'uavcan.equipment.range_sensor.Measurment'"
