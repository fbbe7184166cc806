file: dronecan.yaml
replace: "type: uavcan.equipment.ahrs.RawIMU\n    group: angular_rate\n    signals:\n      wx: {field: \"rate_gyro_latest[0]\"}\n      wy: {field: \"rate_gyro_latest[1]\"}\n      wz: {field: \"rate_gyro_latest[2]\"}"
with: "type: uavcan.navigation.GlobalNavigationSolution\n    group: angular_rate\n    signals:\n      wx: {field: longitude}"
expect: "spec/dronecan.yaml:{line+3}:19: inputs.imu_rate.signals.wx.field: longitude is saturated float64: the node reads float16 and float32 fields only"
