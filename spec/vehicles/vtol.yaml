# VTOL land detector: the multicopter detector, one to one, in hover; disabled in
# fixed-wing mode; and after having been in the air, a filtered airspeed above
# LNDFW_AIRSPD_MAX keeps it not landed (wind on the ground does not fake a take-off,
# a fast roll-out does not fake a landing). PX4 1.14+ VtolLandDetector.
vehicle: vtol
extends: mc
description: VTOL - the multicopter detector in hover, disabled in fixed-wing mode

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
  # PX4 remembers whether the previous step's landed request was false ("was in air").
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
