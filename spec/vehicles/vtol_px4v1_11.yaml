# VTOL land detector as PX4 1.11 ran it (a replay profile: landtools/px4log picks it for a
# VTOL log of that release; docs/replay.md). PX4's VtolLandDetector derives from its
# multicopter detector, so this starts from mc_px4v1_11 (1.11's hover rules) and adds what
# VtolLandDetector.cpp of 1.11 adds, the same as vtol.yaml adds to mc (1.14+):
#   - in fixed-wing mode (vehicle_type) maybe landed and landed follow disarmed only, and
#     there is no freefall;
#   - once in the air (the previous step's landed request false), a filtered
#     airspeed_validated true airspeed above LNDFW_AIRSPD_MAX keeps it not landed; the
#     filter is zeroed while the airspeed is not finite or older than 1 s.
# These elements repeat vtol.yaml's: a vehicle extends one base.
vehicle: vtol_px4v1_11
extends: mc_px4v1_11
description: VTOL as PX4 1.11 detected landing (replay profile)

constants:
  AIRSPEED_DECAY: {value: 0.95, description: "Airspeed filter: share kept per step"}
  AIRSPEED_GAIN:  {value: 0.05, description: "Airspeed filter: share of the new sample"}

elements:
  - condition: fixed_wing_mode
    expr: vehicle_type == vehicle_type.fixed_wing
    on_lost: false
  - filter: airspeed_f
    input: airspeed
    decay: AIRSPEED_DECAY
    gain: AIRSPEED_GAIN
    reset_when: not ok(airspeed)
  - condition: landed_request_mc
    expr: "disarmed or maybe_landed"
  - condition: landed_request_vtol
    expr: "fixed_wing_mode ? disarmed : landed_request_mc and not (not prev(landed_request_vtol) and airspeed_f > LNDFW_AIRSPD_MAX)"
  - let: landed_request
    expr: landed_request_vtol
  - let: maybe_landed_request
    expr: "fixed_wing_mode ? disarmed : (disarmed or (minimum_thrust and not freefall and no_rotation and (ok(vz) ? ground_contact : minimum_thrust_long)))"
  - let: freefall_request
    expr: not fixed_wing_mode and norm(ax, ay, az) < FREEFALL_ACC
