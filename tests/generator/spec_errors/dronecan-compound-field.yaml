file: dronecan.yaml
replace: 'wx: {field: "rate_gyro_latest[0]"}'
with: 'wx: {field: timestamp}'
expect: "spec/dronecan.yaml:{line}:19: inputs.imu_rate.signals.wx.field: timestamp is a uavcan.Timestamp, not a number: bind one of its fields"
