# Multicopter land detector (PX4 1.14+ semantics; docs/semantics.md gives the reasons).
#
# Element kinds:
#   let:       a named number or flag, computed from its expression wherever used
#   condition: a flag; `only_if` false makes it hold (it does not apply);
#              `on_lost` is its value when a signal it needs is lost (default true,
#              as the reference page says)
#   timer:     a flag that follows `set` after it held for `rise` s (or stopped for `fall` s)
#   state:     a timer that is also an output (see spec/landd.yaml outputs.states)
#   hold:      a number sampled from `value` whenever `when` holds; `initial` until the first sample
#              (a hold may read itself: the value before this step)
#   filter:    a first-order filter, y = decay * y + gain * input each step `when` holds,
#              `reset_to` (default 0) while `reset_when` holds
#   States and timers take `on_lost` (default false) when their `set` needs a lost signal.
# Elements may be listed in any order: each is evaluated after what it reads.
# prev(x) reads x as it was after the previous step (and orders x after the reader).
# `extends: v` starts from vehicle v's constants and elements; an element of the same
# name replaces v's.
vehicle: mc
extends: common
description: Multicopter (and a VTOL in hover)
chain: [maybe_landed, landed]   # each entered only within the one before (make verify); the 8-second
                                # rule reaches maybe landed without ground contact, so it is not in the chain

constants:
  WIDEN_FACTOR:          {value: 2.5, description: Vertical-speed and rotation limits are widened by this while `widened` holds}
  DESCEND_FACTOR:        {value: 1.1, description: Descend intent needs a down setpoint of this times LNDMC_Z_VEL_MAX}
  LOW_THRUST_FRAC:       {value: 0.3, description: "Ground-contact thrust limit as a share of the range MPC_THR_MIN to hover"}
  LOW_THRUST_FRAC_HTE:   {value: 0.6, description: The same share while a hover-thrust estimate is in use}
  MIN_THRUST_FRAC:       {value: 0.1, description: "Maybe-landed thrust limit as a share of the range MPC_THR_MIN to hover"}
  MANUAL_THRUST_MARGIN:  {value: 0.01, description: Maybe-landed thrust limit above MPC_MANTHR_MIN in manual modes}
  CLOSE_TO_GROUND:       {value: 1.0, unit: m, description: "With a distance sensor, ground contact needs the ground closer than this"}
  NO_RANGE_DWELL_FACTOR: {value: 3.0, description: Stage dwell multiplier while a fitted distance sensor has no reading}
  MIN_THRUST_ONLY_TIME:  {value: 8.0, unit: s, description: "Without a vertical estimate, maybe landed needs minimum thrust this long"}
  FREEFALL_ACC:          {value: 2.0, unit: m/s^2, description: Specific-force norm below which the vehicle is falling}
  FREEFALL_TIME:         {value: 0.3, unit: s, description: Time the specific force must stay low to declare freefall}
  HTE_RECENT_TIME:       {value: 1.0, unit: s, description: A hover-thrust estimate counts as available this long after its last valid sample}

elements:
  # --- which state widens the movement limits (PX4 1.14+: landed; before: maybe_landed)
  - let: widened
    expr: prev(landed)

  # --- hover thrust in use
  - hold: hover_estimate
    value: hover_thrust
    when: MPC_USE_HTE == 1
    initial: MPC_THR_HOVER
  - let: hover
    expr: "MPC_USE_HTE == 1 ? hover_estimate : MPC_THR_HOVER"
  - timer: hte_recent
    set: MPC_USE_HTE == 1 and hte_valid
    on_lost: false
    fall: HTE_RECENT_TIME
  - hold: hte_in_use           # an estimate that goes away during a descent stays in use
    value: "hte_recent ? 1 : 0"
    when: not prev(in_descend) or hte_recent
    initial: 0

  # --- ground contact
  - condition: low_thrust
    expr: "thrust <= MPC_THR_MIN + (hover - MPC_THR_MIN) * (hte_in_use == 1 ? LOW_THRUST_FRAC_HTE : LOW_THRUST_FRAC)"
    on_lost: false             # thrust is our own controller's output: unknown is never low
  - let: vz_limit
    expr: "LNDMC_Z_VEL_MAX * (widened ? WIDEN_FACTOR : 1)"
  - condition: no_vertical_movement
    expr: (ok(vz) and abs(vz) < vz_limit) or (ok(z_deriv) and abs(z_deriv) < vz_limit)
  - condition: no_horizontal_movement
    expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX
  - condition: in_descend
    expr: climb_rate_control and vz_setpoint >= DESCEND_FACTOR * LNDMC_Z_VEL_MAX
    on_lost: false
  - condition: descend_intent  # ground contact requires commanded descent until maybe landed
    expr: in_descend
    only_if: climb_rate_control and not prev(maybe_landed) and not prev(landed)
  - hold: dist_observable      # once a range sensor reports, it is expected for the rest of the boot
    value: 1
    when: dist_sensor_fitted
    initial: 0
  - condition: close_to_ground_or_skipped
    expr: dist_bottom < CLOSE_TO_GROUND
    only_if: dist_observable == 1 and ok(dist_bottom)
  - let: stage_dwell
    expr: "LNDMC_TRIG_TIME / 3 * (dist_observable == 1 and not ok(dist_bottom) ? NO_RANGE_DWELL_FACTOR : 1)"
  - state: ground_contact
    set: disarmed or (close_to_ground_or_skipped and low_thrust and descend_intent and no_horizontal_movement and no_vertical_movement)
    rise: stage_dwell
    initial: true

  # --- maybe landed
  - let: freefall_request
    expr: norm(ax, ay, az) < FREEFALL_ACC
  - state: freefall
    set: freefall_request
    on_lost: false
    rise: FREEFALL_TIME
    initial: false
  - condition: minimum_thrust
    expr: "thrust <= (climb_rate_control ? MPC_THR_MIN + (hover - MPC_THR_MIN) * MIN_THRUST_FRAC : MPC_MANTHR_MIN + MANUAL_THRUST_MARGIN)"
    on_lost: false
  - timer: minimum_thrust_long
    set: minimum_thrust
    rise: MIN_THRUST_ONLY_TIME
  - condition: no_rotation
    expr: "norm(wx, wy) <= radians(LNDMC_ROT_MAX) * (widened ? WIDEN_FACTOR : 1)"
  - let: maybe_landed_request
    expr: "disarmed or (minimum_thrust and not freefall and no_rotation and (ok(vz) ? ground_contact : minimum_thrust_long))"
  - state: maybe_landed
    set: maybe_landed_request
    rise: stage_dwell
    initial: true

  # --- landed: maybe landed held for one more stage
  - let: landed_request
    expr: disarmed or maybe_landed
  - state: landed
    set: landed_request
    rise: stage_dwell
    initial: true

  # --- ground effect
  - condition: below_ground_effect_height
    expr: LNDMC_ALT_GND > 0 and dist_bottom < LNDMC_ALT_GND
    on_lost: false
  - state: in_ground_effect
    set: (in_descend and no_horizontal_movement) or (below_ground_effect_height and takeoff_state == takeoff_state.flight) or takeoff_state == takeoff_state.rampup
    on_lost: false
    initial: false
