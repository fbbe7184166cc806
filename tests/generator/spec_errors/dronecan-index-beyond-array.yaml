file: dronecan.yaml
replace: 'wz: {field: "rate_gyro_latest[2]"}'
with: 'wz: {field: "rate_gyro_latest[3]"}'
expect: "spec/dronecan.yaml:{line}:19: inputs.imu_rate.signals.wz.field: rate_gyro_latest holds at most 3 elements, index 3 is beyond"
