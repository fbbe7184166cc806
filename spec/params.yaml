# Detector parameters, with PX4's names, units, defaults and ranges.
# A change at run time is checked against its range and then against every rule;
# a rejected change leaves the detector untouched.
parameters:
  LNDMC_TRIG_TIME:
    type: float
    unit: s
    default: 1.0
    min: 0.1
    max: 10.0
    description: Total time to pass through ground contact, maybe landed and landed (a third each).
  LNDMC_Z_VEL_MAX:
    type: float
    unit: m/s
    default: 0.25
    min: 0.0
    max: 5.0
    description: Vertical speed below which the vehicle is not moving vertically.
  LNDMC_XY_VEL_MAX:
    type: float
    unit: m/s
    default: 1.5
    min: 0.0
    max: 20.0
    description: Horizontal speed below which the vehicle is not moving horizontally.
  LNDMC_ROT_MAX:
    type: float
    unit: deg/s
    default: 20.0
    min: 0.0
    max: 360.0
    description: Roll/pitch rate below which the vehicle is not rotating.
  LNDMC_ALT_GND:
    type: float
    unit: m
    default: 2.0
    min: -1.0
    max: 10.0
    description: Distance to ground below which ground effect is assumed in flight; -1 turns it off.
  MPC_THR_HOVER:
    type: float
    unit: norm
    default: 0.5
    min: 0.1
    max: 0.8
    description: Hover thrust, used until a valid hover-thrust estimate arrives.
  MPC_THR_MIN:
    type: float
    unit: norm
    default: 0.12
    min: 0.05
    max: 1.0
    description: Minimum collective thrust in auto and assisted modes.
  MPC_MANTHR_MIN:
    type: float
    unit: norm
    default: 0.08
    min: 0.0
    max: 1.0
    description: Minimum thrust in manual (non height-rate controlled) modes.
  MPC_USE_HTE:
    type: bool
    unit: ""
    default: 1
    min: 0
    max: 1
    description: Use the hover-thrust estimate instead of MPC_THR_HOVER once one is valid.
  MPC_LAND_CRWL:
    type: float
    unit: m/s
    default: 0.3
    min: 0.1
    max: 10.0
    description: Descent speed of the last landing stage with a working distance sensor.
  COM_DISARM_LAND:
    type: float
    unit: s
    default: 2.0
    min: -1.0
    max: 20.0
    description: Time landed before an automatic disarm; -1 (or 0, as in PX4) never disarms.
  LNDFW_AIRSPD_MAX:
    type: float
    unit: m/s
    default: 6.0
    min: 2.0
    max: 30.0
    description: Fixed wing, and VTOL after flight - filtered airspeed below which the vehicle can be landed.
  LNDFW_VEL_XY_MAX:
    type: float
    unit: m/s
    default: 5.0
    min: 0.5
    max: 10.0
    description: Fixed wing - filtered ground speed below which the vehicle can be landed (0.7x without airspeed).
  LNDFW_VEL_Z_MAX:
    type: float
    unit: m/s
    default: 1.0
    min: 0.1
    max: 20.0
    description: Fixed wing - filtered vertical speed below which the vehicle can be landed.
  LNDFW_XYACC_MAX:
    type: float
    unit: m/s^2
    default: 8.0
    min: 2.0
    max: 15.0
    description: Fixed wing - filtered horizontal acceleration below which the vehicle can be landed.
  LNDFW_TRIG_TIME:
    type: float
    unit: s
    default: 2.0
    min: 0.1
    max: 10.0
    description: Fixed wing - time all landed conditions must hold.
  LNDFW_ROT_MAX:
    type: float
    unit: deg/s
    default: 0.5
    min: 0.1
    max: 100.0
    description: Fixed wing - filtered rotation limit, used only when neither airspeed nor ground speed is usable.
  FW_LAUN_DETCN_ON:
    type: bool
    unit: ""
    default: 0
    min: 0
    max: 1
    description: Fixed wing launch detection - landed holds until a launch is detected.
  FW_LAUN_AC_THLD:
    type: float
    unit: m/s^2
    default: 30.0
    min: 0.0
    max: 100.0
    description: Launch detection - forward specific force above which a launch is under way.
  FW_LAUN_AC_T:
    type: float
    unit: s
    default: 0.05
    min: 0.0
    max: 5.0
    description: Launch detection - time the forward specific force must stay above FW_LAUN_AC_THLD.

rules:
  - name: crawl_faster_than_zvel
    check: MPC_LAND_CRWL > LNDMC_Z_VEL_MAX
    reason: MPC_LAND_CRWL must be larger than LNDMC_Z_VEL_MAX, or a crawling descent looks like standing still
  - name: thr_min_below_hover
    check: MPC_THR_MIN < MPC_THR_HOVER
    reason: MPC_THR_MIN must be below MPC_THR_HOVER, or the low-thrust limits collapse
  - name: manthr_min_below_hover
    check: MPC_MANTHR_MIN < MPC_THR_HOVER
    reason: MPC_MANTHR_MIN must be below MPC_THR_HOVER, or manual flight at hover looks like minimum thrust
