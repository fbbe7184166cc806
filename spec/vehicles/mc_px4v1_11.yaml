# Multicopter land detector as PX4 1.11 ran it (a replay profile: landtools/px4log picks it
# for logs of that release; docs/replay.md). It starts from mc_px4v1_12 (1.12-1.13: the
# 2 s land phase, |vz| against min(0.45 * MPC_LAND_SPEED, LNDMC_Z_VEL_MAX)) and replaces
# what 1.11 did differently (MulticopterLandDetector.cpp / LandDetector.cpp of 1.11):
#   - fixed stage times: ground contact 350 ms, maybe landed 250 ms, landed 300 ms
#     (GROUND_CONTACT_TRIGGER_TIME_US, MAYBE_LAND_DETECTOR_TRIGGER_TIME_US,
#     LAND_DETECTOR_TRIGGER_TIME_US; LNDMC_TRIG_TIME is not read);
#   - no range-sensor rules: no close-to-ground check, no x3 dwell;
#   - descend intent from vehicle_local_position_setpoint's vz (the converter's choice of
#     topic; the same threshold, 0.9 * MPC_LAND_SPEED). 1.11 also took an acceleration
#     setpoint of 100 m/s^2 or more down as descent: its position controller publishes
#     exactly that (vz NaN) from ground contact on in a landing, to bring the thrust to idle,
#     so ground contact holds through the settling. landd's input is a speed: the converter
#     sends such a setpoint as the fastest descent vz_setpoint holds (landtools/px4log,
#     the profile's descent_acceleration_sp).
# As in 1.12+: stages evaluated ground contact, maybe landed, landed, each flag published.
vehicle: mc_px4v1_11
extends: mc_px4v1_12
description: Multicopter as PX4 1.11 detected landing (replay profile)

constants:
  GROUND_CONTACT_TIME: {value: 0.35, unit: s, description: "Ground contact: conditions held this long (PX4 1.11 GROUND_CONTACT_TRIGGER_TIME_US)"}
  MAYBE_LANDED_TIME:   {value: 0.25, unit: s, description: "Maybe landed: conditions held this long (MAYBE_LAND_DETECTOR_TRIGGER_TIME_US)"}
  LANDED_TIME:         {value: 0.3, unit: s, description: "Landed: maybe landed held this long (LAND_DETECTOR_TRIGGER_TIME_US)"}

elements:
  - condition: close_to_ground_or_skipped  # no distance-sensor rule in this release
    expr: "true"
  - state: ground_contact
    set: disarmed or (close_to_ground_or_skipped and low_thrust and descend_intent and no_horizontal_movement and no_vertical_movement)
    rise: GROUND_CONTACT_TIME
    initial: true
  - state: maybe_landed
    set: maybe_landed_request
    rise: MAYBE_LANDED_TIME
    initial: true
  # PX4's landed hysteresis: maybe landed (or disarmed) held 300 ms. Published as landed only
  # with maybe landed, which changes nothing in time: maybe landed's request is true from
  # the first step landed's is (disarmed is in both) and needs 250 ms < 300 ms, and armed,
  # landed's request is maybe landed itself. It lets `make verify` prove the chain, which
  # its tick abstraction of unequal dwell times could not order.
  - timer: landed_h
    set: landed_request
    rise: LANDED_TIME
    initial: true
  - state: landed
    set: landed_h and maybe_landed
    initial: true
