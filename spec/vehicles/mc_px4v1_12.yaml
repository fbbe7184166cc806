# Multicopter land detector as PX4 1.12 and 1.13 ran it (a replay profile: landtools/px4log
# picks it for logs of those releases; docs/replay.md). It starts from mc (PX4 1.14+) and
# replaces what those releases did differently (MulticopterLandDetector.cpp of 1.12-1.13):
#   - the limits are widened (x2.5) during the 2 s after maybe landed began
#     (LAND_DETECTOR_LAND_PHASE_TIME_US, counted from _landed_time, which the landed stage
#     sets on the first step it sees maybe landed), not while landed;
#   - vertical movement: |vz| above min(0.5 * 0.9 * MPC_LAND_SPEED, LNDMC_Z_VEL_MAX), in
#     those 2 s above 2.5 * LNDMC_Z_VEL_MAX; without a vertical velocity (v_z_valid false or
#     local position older than 1 s) the vehicle counts as moving; z_deriv is not read;
#   - descend intent: the trajectory setpoint's vz at least 0.9 * MPC_LAND_SPEED (the last
#     one received is kept);
#   - the thrust was actuator_controls_0[3] (the converter's business, not the spec's);
#     rotational_movement was not yet published (landd's condition bits are its own).
# As in mc: stages of LNDMC_TRIG_TIME / 3 (x3 while a fitted range sensor has no reading),
# evaluated ground contact, maybe landed, landed; every stage's flag published.
vehicle: mc_px4v1_12
extends: mc
description: Multicopter as PX4 1.12-1.13 detected landing (replay profile)

constants:
  LAND_PHASE_TIME:  {value: 2.0, unit: s, description: "Limits are widened this long after maybe landed began (LAND_DETECTOR_LAND_PHASE_TIME_US)"}
  LAND_SPEED:       {value: 0.7, unit: m/s, description: "MPC_LAND_SPEED (PX4 default; not a landd parameter yet)"}
  LAND_SPEED_SHARE: {value: 0.9, description: "Descend intent needs a down setpoint of this share of MPC_LAND_SPEED"}
  CLIMB_RATE_SHARE: {value: 0.5, description: "Vertical-speed limit: at most this share of the descend threshold"}

elements:
  # --- the 2 s after (the previous step's) maybe landed began: wider limits
  - timer: land_phase_over
    set: prev(maybe_landed)
    rise: LAND_PHASE_TIME
  - let: widened
    expr: prev(maybe_landed) and not land_phase_over

  - let: descend_threshold
    expr: LAND_SPEED_SHARE * max(LAND_SPEED, 0.1)
  - let: vz_limit
    expr: "widened ? LNDMC_Z_VEL_MAX * WIDEN_FACTOR : min(CLIMB_RATE_SHARE * descend_threshold, LNDMC_Z_VEL_MAX)"
  - condition: no_vertical_movement   # no vertical velocity: moving (PX4 vertical_movement = true)
    expr: abs(vz) <= vz_limit
    on_lost: false
  - condition: in_descend
    expr: climb_rate_control and vz_setpoint >= descend_threshold
    on_lost: false
