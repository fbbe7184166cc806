# Multicopter land detector as PX4 1.8 and 1.9 ran it (a replay profile: landtools/px4log picks
# it for logs of those releases; docs/replay.md). It starts from mc (PX4 1.14+) and replaces
# what those releases did differently (MulticopterLandDetector.cpp / LandDetector.cpp of
# 1.8-1.9):
#   - fixed stage times: ground contact 350 ms, maybe landed 250 ms, landed 300 ms
#     (LNDMC_TRIG_TIME came later);
#   - the stages were updated in the order freefall, landed, maybe landed, ground contact,
#     so each stage reads the previous step's value of the stage before it (prev());
#   - one published state at a time, by priority: freefall, landed, maybe landed,
#     ground contact (vehicle_land_detected's flags are exclusive);
#   - vertical movement: |z_deriv| above min(LNDMC_Z_VEL_MAX, 0.5 * 0.9 * MPC_LAND_SPEED),
#     or, during the 2 s after maybe landed began, |vz| above 2.5 * LNDMC_Z_VEL_MAX; the
#     rotation limit (all three axes, yaw too) is widened by 2.5 in those 2 s as well;
#   - ground contact: (low thrust, 0.3 of the range, or a commanded descent of at least
#     0.9 * MPC_LAND_SPEED without vertical movement) and no movement; movement counts only
#     with position (horizontal) / altitude (vertical) lock;
#   - maybe landed: minimal thrust and no rotation and ground contact; without altitude
#     lock, minimal thrust and no rotation for 8 s; no freefall check;
#   - no hover-thrust estimate: MPC_THR_HOVER throughout; no distance-sensor rules.
# Ground effect is as 1.8 had it (descending and not moving horizontally); not compared.
vehicle: mc_px4v1_9
extends: mc
# Exclusive published states (only one of freefall, landed, maybe landed, ground contact
# at a time): landed does not imply maybe landed, so there is no chain to check.
chain: []
description: Multicopter as PX4 1.8-1.9 detected landing (replay profile)

constants:
  GROUND_CONTACT_TIME: {value: 0.35, unit: s, description: "Ground contact: conditions held this long (PX4 1.8-1.9 GROUND_CONTACT_TRIGGER_TIME_US)"}
  MAYBE_LANDED_TIME:   {value: 0.25, unit: s, description: "Maybe landed: conditions held this long (MAYBE_LAND_DETECTOR_TRIGGER_TIME_US)"}
  LANDED_TIME:         {value: 0.3, unit: s, description: "Landed: maybe landed held this long (LAND_DETECTOR_TRIGGER_TIME_US)"}
  LAND_PHASE_TIME:     {value: 2.0, unit: s, description: "Limits are widened this long after maybe landed began (LAND_DETECTOR_LAND_PHASE_TIME_US)"}
  LAND_SPEED:          {value: 0.7, unit: m/s, description: "MPC_LAND_SPEED (PX4 default; not a landd parameter yet)"}
  LAND_SPEED_SHARE:    {value: 0.9, description: "Descend intent needs a down setpoint of this share of MPC_LAND_SPEED"}
  CLIMB_RATE_SHARE:    {value: 0.5, description: "Vertical-speed limit: at most this share of the descend threshold"}

elements:
  # --- no hover-thrust estimate in these releases
  - let: hover
    expr: MPC_THR_HOVER

  # --- the 2 s after (the previous step's) maybe landed began: wider limits
  - timer: land_phase_over
    set: prev(maybe_landed_h)
    rise: LAND_PHASE_TIME
  - let: widened
    expr: prev(maybe_landed_h) and not land_phase_over

  # --- ground contact
  - condition: low_thrust
    expr: "thrust <= MPC_THR_MIN + (hover - MPC_THR_MIN) * LOW_THRUST_FRAC"
    on_lost: false
  - let: descend_threshold
    expr: LAND_SPEED_SHARE * max(LAND_SPEED, 0.1)
  - condition: no_vertical_movement   # lost altitude (z_valid false): movement not judged
    expr: "widened ? abs(vz) <= LNDMC_Z_VEL_MAX * WIDEN_FACTOR : abs(z_deriv) <= min(CLIMB_RATE_SHARE * descend_threshold, LNDMC_Z_VEL_MAX)"
  - condition: no_horizontal_movement # lost horizontal velocity (no position lock): not judged
    expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX
  - condition: in_descend             # the setpoint counts while fresh (the converter: 0.5 s)
    expr: climb_rate_control and vz_setpoint >= descend_threshold
    on_lost: false
  - condition: close_to_ground_or_skipped  # no distance-sensor rule in these releases
    expr: "true"
  - timer: ground_contact_h
    set: disarmed or ((low_thrust or (in_descend and no_vertical_movement)) and no_horizontal_movement and no_vertical_movement)
    rise: GROUND_CONTACT_TIME
    initial: true

  # --- maybe landed
  - condition: no_rotation
    expr: "max(abs(wx), max(abs(wy), abs(wz))) <= radians(LNDMC_ROT_MAX) * (widened ? WIDEN_FACTOR : 1)"
  - timer: maybe_landed_h
    set: "disarmed or (no_rotation and (ok(z_deriv) ? (minimum_thrust and prev(ground_contact_h)) : minimum_thrust_long))"
    rise: MAYBE_LANDED_TIME
    initial: true

  # --- landed
  - timer: landed_h
    set: disarmed or prev(maybe_landed_h)
    rise: LANDED_TIME
    initial: true

  # --- freefall: as mc (norm of the specific force below 2 m/s^2 for 0.3 s: LNDMC_FFALL_THR
  #     and LNDMC_FFALL_TTRI at their defaults); the published states, one at a time
  - state: landed
    set: landed_h and not freefall
    initial: true
  - state: maybe_landed
    set: maybe_landed_h and not landed_h and not freefall
    initial: false
  - state: ground_contact
    set: ground_contact_h and not maybe_landed_h and not landed_h and not freefall
    initial: false

  # --- ground effect (not compared): descending and not moving horizontally
  - state: in_ground_effect
    set: in_descend and no_horizontal_movement
    initial: false
