# DroneCAN (UAVCAN v0): which standard messages of a stock DroneCAN bus feed which input
# group (spec/inputs.yaml), and landd's outputs as messages of its own DSDL types
# (dsdl/landd/). Optional: without this file the spec has no DroneCAN side. The generator
# (generator/dronecan.py) reads the DSDL with the `dronecan` package's parser and renders
# gen/landd_dronecan.[ch]: one decoder per input binding, one encoder per output
# (docs/dronecan.md).
#
# inputs.<binding>: a message type by full name, the group it fills, optionally
#   source_node (1..127: only that node's messages; default any) and type_id (default the
#   DSDL's). signals.<signal> (a signal of the group; one not listed is "not available"):
#     field: PATH          a DSDL field: nested (a.b), an element (a[2])
#     reduce: mean|min|max  over a variable array's elements present (range: [first, last]
#                          limits the indexes); none present is "not available"
#     scale, offset        physical = raw * scale + offset (float signals)
#     in: [VALUES]         a bool signal true when the integer field is one of VALUES
#                          (numbers or the type's constant names)
#     invalid: [VALUES]    raw values meaning "not available"
#     available_if: {field: PATH, in: [VALUES]} (or not_in): the signal is "not available"
#                          unless another field says it is (a fix status, a reading type)
#     const: N             a fixed value, for what the bus does not carry
#   A float field's NaN stays NaN: "not available" to the detector (spec/inputs.yaml).
# outputs.<binding>: a message type (landd's namespace), optionally type_id (vendor range
#   20000..21999; default the DSDL file's) and priority (0..31, default 16); fields.<DSDL
#   field>: what it carries, as spec/frames.yaml's output sources (state.<name>,
#   conditions, node.<field>, const.<N>). Every non-void field is bound.
rx_sessions: 8            # reassembly sessions, one per (message type, source node) in use
transfer_timeout: 2.0     # s; DroneCAN's transfer-ID timeout

inputs:
  gnss_velocity:
    type: uavcan.equipment.gnss.Fix2
    group: local_velocity
    signals:
      # NED velocity is only a velocity with a 3D fix: otherwise not available
      vx: {field: "ned_velocity[0]", available_if: {field: status, in: [STATUS_3D_FIX]}}
      vy: {field: "ned_velocity[1]", available_if: {field: status, in: [STATUS_3D_FIX]}}
      vz: {field: "ned_velocity[2]", available_if: {field: status, in: [STATUS_3D_FIX]}}
      # no position estimate on the bus: the GNSS down velocity stands in for its derivative
      z_deriv: {field: "ned_velocity[2]", available_if: {field: status, in: [STATUS_3D_FIX]}}
      v_xy_valid: {field: status, in: [STATUS_3D_FIX]}
      v_z_valid: {field: status, in: [STATUS_3D_FIX]}
      z_valid: {field: status, in: [STATUS_3D_FIX]}
  rangefinder:
    type: uavcan.equipment.range_sensor.Measurement
    group: distance
    signals:
      dist_bottom: {field: range, available_if: {field: reading_type, in: [READING_TYPE_VALID_RANGE]}}
      dist_bottom_valid: {field: reading_type, in: [READING_TYPE_VALID_RANGE]}
      dist_sensor_fitted: {const: 1}
  imu_rate:
    type: uavcan.equipment.ahrs.RawIMU
    group: angular_rate
    signals:
      wx: {field: "rate_gyro_latest[0]"}
      wy: {field: "rate_gyro_latest[1]"}
      wz: {field: "rate_gyro_latest[2]"}
  imu_accel:
    type: uavcan.equipment.ahrs.RawIMU
    group: acceleration
    signals:
      ax: {field: "accelerometer_latest[0]"}
      ay: {field: "accelerometer_latest[1]"}
      az: {field: "accelerometer_latest[2]"}
  esc_command:
    type: uavcan.equipment.esc.RawCommand
    group: thrust_status
    signals:
      # the ESC commands present, -8192..8191; their mean as a fraction of full scale
      thrust: {field: cmd, reduce: mean, scale: 0.00012208521548040532}   # 1/8191
      hte_valid: {const: 0}       # no hover-thrust estimate on the bus
  arming:
    type: uavcan.equipment.safety.ArmingStatus
    group: vehicle_status
    signals:
      armed: {field: status, in: [STATUS_FULLY_ARMED]}
      # The stock-bus profile's stand-ins for what no DroneCAN message carries
      # (docs/semantics.md "DroneCAN: the stock-bus profile"): a height-rate mode with its
      # descent taken as commanded (PX4's auto-mode thrust limit; the descend-intent condition
      # met, so GNSS vertical speed alone decides), no take-off state, a multicopter, no
      # transition, no airspeed.
      climb_rate_control: {const: 1}
      vz_setpoint: {const: 20.0}
      vz_setpoint_valid: {const: 1}
      takeoff_state: {const: 0}
      vehicle_type: {const: 1}
      in_transition: {const: 0}
      airspeed_valid: {const: 0}

outputs:
  land_state:
    type: landd.LandState
    fields:
      ground_contact: state.ground_contact
      maybe_landed: state.maybe_landed
      landed: state.landed
      freefall: state.freefall
      in_ground_effect: state.in_ground_effect
      disarm_request: state.disarm_request
      conditions: conditions
      lost_groups: node.lost_groups
      disarm_waits: node.disarm_waits
  disarm:
    type: landd.DisarmRequest
    fields:
      reason: const.1
