# Input signals, in groups that arrive together (one group is one CAN frame on the node).
# A group not refreshed within `timeout` counts as lost, and so do all its signals.
# A signal is also lost when its value is NaN/Inf or outside [min, max], or when the
# flag named by `valid_by` is false or lost. Booleans are 0 or 1.
groups:
  local_velocity:
    timeout: 1.0          # s; PX4 treats local position older than 1 s as unavailable
    description: Velocity estimate in NED (vehicle_local_position).
    signals:
      vx:         {type: float, unit: m/s, min: -100.0, max: 100.0, valid_by: v_xy_valid, description: North velocity}
      vy:         {type: float, unit: m/s, min: -100.0, max: 100.0, valid_by: v_xy_valid, description: East velocity}
      vz:         {type: float, unit: m/s, min: -100.0, max: 100.0, valid_by: v_z_valid, description: Down velocity}
      z_deriv:    {type: float, unit: m/s, min: -40.0, max: 40.0, valid_by: z_valid, description: Derivative of the down position estimate}
      v_xy_valid: {type: bool, description: Horizontal velocity estimate valid}
      v_z_valid:  {type: bool, description: Vertical velocity estimate valid}
      z_valid:    {type: bool, description: Vertical position estimate valid}
  distance:
    timeout: 1.0
    description: Distance to ground (vehicle_local_position.dist_bottom*).
    signals:
      dist_bottom:        {type: float, unit: m, min: 0.0, max: 600.0, valid_by: dist_bottom_valid, description: Distance to ground}
      dist_bottom_valid:  {type: bool, description: Distance to ground currently measured}
      dist_sensor_fitted: {type: bool, description: A range sensor provides the distance (dist_bottom_sensor_bitfield RANGE)}
  angular_rate:
    timeout: 0.5
    description: Body angular rate (vehicle_angular_velocity).
    signals:
      wx: {type: float, unit: rad/s, min: -35.0, max: 35.0, description: Roll rate}
      wy: {type: float, unit: rad/s, min: -35.0, max: 35.0, description: Pitch rate}
      wz: {type: float, unit: rad/s, min: -35.0, max: 35.0, description: Yaw rate}
  acceleration:
    timeout: 0.5
    description: Specific force in body frame (vehicle_acceleration).
    signals:
      ax: {type: float, unit: m/s^2, min: -160.0, max: 160.0, description: Specific force x}
      ay: {type: float, unit: m/s^2, min: -160.0, max: 160.0, description: Specific force y}
      az: {type: float, unit: m/s^2, min: -160.0, max: 160.0, description: Specific force z}
  thrust_status:
    timeout: 0.5
    description: Collective thrust and the hover-thrust estimate.
    signals:
      thrust:       {type: float, unit: norm, min: 0.0, max: 1.0, description: "Collective thrust setpoint, -vehicle_thrust_setpoint.xyz[2]"}
      hover_thrust: {type: float, unit: norm, min: 0.0, max: 1.0, valid_by: hte_valid, description: Hover-thrust estimate}
      hte_valid:    {type: bool, description: Hover-thrust estimate valid}
  vehicle_status:
    timeout: 1.0
    description: Arming, control mode, setpoint, take-off state and vehicle type.
    signals:
      armed:              {type: bool, description: Vehicle armed}
      climb_rate_control: {type: bool, description: Height-rate controlled mode (flag_control_climb_rate_enabled)}
      vz_setpoint:        {type: float, unit: m/s, min: -20.0, max: 20.0, valid_by: vz_setpoint_valid, description: "Vertical velocity setpoint, NED: positive down"}
      vz_setpoint_valid:  {type: bool, description: Vertical velocity setpoint is finite}
      takeoff_state:      {type: enum, values: {disarmed: 0, spoolup: 1, ready_for_takeoff: 2, rampup: 3, flight: 4}, description: takeoff_status.takeoff_state}
      vehicle_type:       {type: enum, values: {unknown: 0, rotary_wing: 1, fixed_wing: 2, rover: 3}, description: vehicle_status.vehicle_type (a VTOL reports its current mode)}
      in_transition:      {type: bool, description: VTOL in transition}
      airspeed:           {type: float, unit: m/s, min: 0.0, max: 150.0, valid_by: airspeed_valid, description: Calibrated airspeed}
      airspeed_valid:     {type: bool, description: Airspeed measurement valid}
