# Multicopter land detector as PX4 1.10 ran it (a replay profile: landtools/px4log picks it
# for logs of that release; docs/replay.md). It starts from mc_px4v1_9 (1.8-1.9: the 50 Hz
# timer, fixed 350 / 250 / 300 ms stages read one step late, the 2 s land phase, the 8 s rule,
# (low thrust or a commanded descent without vertical movement) for ground contact) and
# replaces what 1.10's MulticopterLandDetector.cpp / LandDetector.cpp did differently:
#   - vertical movement outside the land phase: |vz| (not z_deriv) above
#     min(LNDMC_Z_VEL_MAX, 0.5 * 0.9 * MPC_LAND_SPEED);
#   - every stage's flag published (vehicle_land_detected of 1.10 logs shows ground contact,
#     maybe landed and landed true together), not one state at a time.
# Angular rate from vehicle_angular_velocity, specific force from vehicle_acceleration, the
# position setpoint fresh for 1 s: the converter's business (landtools/px4log/profiles.py).
vehicle: mc_px4v1_10
extends: mc_px4v1_9
description: Multicopter as PX4 1.10 detected landing (replay profile)

elements:
  - condition: no_vertical_movement   # lost altitude (z_valid false): movement not judged
    expr: "widened ? abs(vz) <= LNDMC_Z_VEL_MAX * WIDEN_FACTOR : abs(vz) <= min(CLIMB_RATE_SHARE * descend_threshold, LNDMC_Z_VEL_MAX)"
  # --- every flag published: each stage's own hysteresis (freefall as mc)
  - state: landed
    set: landed_h
    initial: true
  - state: maybe_landed
    set: maybe_landed_h
    initial: true
  - state: ground_contact
    set: ground_contact_h
    initial: true
