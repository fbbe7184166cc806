file: dronecan.yaml
replace: 'wx: {field: "rate_gyro_latest[0]"}'
with: 'wx: {field: "timestamp.msec"}'
expect: "spec/dronecan.yaml:{line}:19: inputs.imu_rate.signals.wx.field: uavcan.Timestamp has no field 'msec' (fields: usec)"
