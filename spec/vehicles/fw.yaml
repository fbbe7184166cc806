# Fixed-wing land detector (PX4 1.14+ FixedwingLandDetector; docs/semantics.md).
# Landed when filtered airspeed, ground speed, vertical speed and horizontal acceleration
# are all below their limits for LNDFW_TRIG_TIME. The filter coefficients are PX4's, per
# detector step; PX4 steps on each local-position update (about 100 Hz).
vehicle: fw
extends: common
description: Fixed wing, with optional launch detection
chain: [landed]

constants:
  VXY_DECAY:      {value: 0.97, description: "Ground-speed filter: share kept per step"}
  VXY_GAIN:       {value: 0.03, description: "Ground-speed filter: share of the new sample"}
  VZ_DECAY:       {value: 0.99, description: Vertical-speed filter}
  VZ_GAIN:        {value: 0.01, description: Vertical-speed filter}
  AIRSPEED_DECAY: {value: 0.95, description: Airspeed filter}
  AIRSPEED_GAIN:  {value: 0.05, description: Airspeed filter}
  ACC_DECAY:      {value: 0.8,  description: "Horizontal-acceleration filter (leaky: its gain sums to 0.98)"}
  ACC_GAIN:       {value: 0.18, description: Horizontal-acceleration filter}
  ROT_DECAY:      {value: 0.95, description: Rotation-rate filter}
  ROT_GAIN:       {value: 0.05, description: Rotation-rate filter}
  NO_AIRSPEED_VXY_FACTOR: {value: 0.7, description: Ground-speed limit factor while airspeed is not usable}

elements:
  - let: position_fresh        # the local-position input is arriving (PX4: updated within 1 s)
    expr: ok(v_z_valid)
  - let: airspeed_usable
    expr: ok(airspeed)

  - filter: ground_speed_f
    input: norm(vx, vy)
    decay: VXY_DECAY
    gain: VXY_GAIN
    when: position_fresh
    reset_when: not ok(vx) or not ok(vy)   # PX4 zeroes it while the horizontal velocity is invalid
  - filter: vertical_speed_f
    input: abs(vz)
    decay: VZ_DECAY
    gain: VZ_GAIN
    when: ok(vz)
  - filter: airspeed_f
    input: airspeed
    decay: AIRSPEED_DECAY
    gain: AIRSPEED_GAIN
    when: position_fresh
    reset_when: not ok(airspeed)
  - filter: horizontal_acc_f
    input: norm(ax, ay)
    decay: ACC_DECAY
    gain: ACC_GAIN
    when: position_fresh and ok(ax) and ok(ay)
  - filter: rotation_f
    input: norm(wx, wy, wz)
    decay: ROT_DECAY
    gain: ROT_GAIN
    when: position_fresh and ok(wx) and ok(wy) and ok(wz)

  - condition: slow_enough
    expr: >-
      airspeed_f < LNDFW_AIRSPD_MAX
      and ground_speed_f < (airspeed_usable ? 1 : NO_AIRSPEED_VXY_FACTOR) * LNDFW_VEL_XY_MAX
      and vertical_speed_f < LNDFW_VEL_Z_MAX
      and horizontal_acc_f < LNDFW_XYACC_MAX
      and (ok(vx) or airspeed_usable or rotation_f < radians(LNDFW_ROT_MAX))

  # Launch detection: forward specific force above FW_LAUN_AC_THLD for FW_LAUN_AC_T.
  - timer: launch_acceleration
    set: ax > FW_LAUN_AC_THLD
    rise: FW_LAUN_AC_T
  - hold: launched             # since arming
    value: "launch_acceleration and not disarmed ? 1 : 0"
    when: launch_acceleration or disarmed
    initial: 0
  - let: waiting_for_launch
    expr: FW_LAUN_DETCN_ON == 1 and launched == 0

  # Position lost while armed: keep the last decision (PX4 assumes landed, which could
  # disarm a vehicle in flight; see docs/semantics.md).
  - state: landed
    set: "disarmed or (waiting_for_launch and prev(landed)) or (position_fresh ? slow_enough : prev(landed))"
    rise: LNDFW_TRIG_TIME
    initial: true

  # PX4's fixed-wing detector reports only landed.
  - state: ground_contact
    set: false
  - state: maybe_landed
    set: false
  - state: freefall
    set: false
  - state: in_ground_effect
    set: false
