# What every vehicle shares: arming and the auto-disarm (COM_DISARM_LAND), as PX4's
# Commander does it. Not a vehicle of its own; vehicles `extends: common`.
vehicle: common
abstract: true
description: Arming and auto-disarm, shared by every vehicle

elements:
  - condition: disarmed
    expr: not armed
    on_lost: false             # arming unknown counts as armed

  # Only after a take-off seen since arming: a detector restarted while armed, on the
  # ground or in the air, never asks for a disarm before a complete landing.
  - hold: flown_since_arming
    value: "armed ? 1 : 0"
    when: not armed or not landed
    initial: 0
  - state: disarm_request
    set: COM_DISARM_LAND > 0 and armed and landed and flown_since_arming == 1
    on_lost: false
    rise: COM_DISARM_LAND
    initial: false
