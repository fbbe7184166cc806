file: dronecan.yaml
replace: 'wx: {field: "rate_gyro_latest[0]"}'
with: 'wx: {field: "rate_gyro_last[0]"}'
expect: "spec/dronecan.yaml:{line}:19: inputs.imu_rate.signals.wx.field: uavcan.equipment.ahrs.RawIMU has no field 'rate_gyro_last' (fields: timestamp, integration_interval, rate_gyro_latest, rate_gyro_integral, accelerometer_latest, accelerometer_integral, covariance)"
