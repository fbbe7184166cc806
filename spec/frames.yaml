# CAN frames the node reads and writes. Input frames carry one input group each
# (spec/inputs.yaml gives the signals' units, ranges and the group's timeout);
# here is only how they are laid out on the bus.
#
# Signal layout: start bit and length as in DBC (little_endian: start is the LSB,
# bit numbering 8*byte + bit; big_endian: start is the MSB in DBC's sawtooth numbering),
# physical = raw * scale + offset. `invalid_raw` marks a raw value meaning "not available"
# (decoded as lost). Booleans are 1-bit unsigned fields with scale 1.
#
# End-to-end protection (docs/e2e.md), optional per frame: add
#   e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 6, counter_nibble: low, max_delta: 3}
# and the frame carries a 4-bit counter (0..14) and a CRC-8 SAE J1850 over the 16-bit
# data ID and the rest of the payload, in the manner of AUTOSAR E2E Profile 1. A received
# frame failing the check is dropped whole (its group ages: lost input), counted by cause
# in node_e2e; an output frame so marked is protected by the node. Every sender of a
# protected input frame must then protect it too, so none is marked here by default.
node:
  step_on: local_velocity   # the core steps on each arrival of this frame (PX4 1.11+: each local position)
  backup_step: 0.05         # s; a timer steps the core when that frame stops (PX4: 50 ms)

frames:
  local_velocity:
    direction: in
    id: 0x100
    dlc: 8
    period: 0.01
    group: local_velocity
    signals:
      vx:         {start: 0,  length: 16, signed: true, scale: 0.01, invalid_raw: -32768}
      vy:         {start: 16, length: 16, signed: true, scale: 0.01, invalid_raw: -32768}
      vz:         {start: 32, length: 16, signed: true, scale: 0.01, invalid_raw: -32768}
      z_deriv:    {start: 48, length: 13, signed: true, scale: 0.01, invalid_raw: -4096}
      v_xy_valid: {start: 61, length: 1}
      v_z_valid:  {start: 62, length: 1}
      z_valid:    {start: 63, length: 1}
  distance:
    direction: in
    id: 0x101
    dlc: 3
    period: 0.02
    group: distance
    signals:
      dist_bottom:        {start: 0,  length: 16, scale: 0.01, invalid_raw: 65535}
      dist_bottom_valid:  {start: 16, length: 1}
      dist_sensor_fitted: {start: 17, length: 1}
  angular_rate:
    direction: in
    id: 0x102
    dlc: 6
    period: 0.01
    group: angular_rate
    signals:
      # scale 0.002: 16 bits at 0.001 reach only +-32.767 rad/s, short of inputs.yaml's +-35
      wx: {start: 0,  length: 16, signed: true, scale: 0.002, invalid_raw: -32768}
      wy: {start: 16, length: 16, signed: true, scale: 0.002, invalid_raw: -32768}
      wz: {start: 32, length: 16, signed: true, scale: 0.002, invalid_raw: -32768}
  acceleration:
    direction: in
    id: 0x103
    dlc: 6
    period: 0.01
    group: acceleration
    signals:
      ax: {start: 0,  length: 16, signed: true, scale: 0.005, invalid_raw: -32768}
      ay: {start: 16, length: 16, signed: true, scale: 0.005, invalid_raw: -32768}
      az: {start: 32, length: 16, signed: true, scale: 0.005, invalid_raw: -32768}
  thrust_status:
    direction: in
    id: 0x104
    dlc: 5
    period: 0.01
    group: thrust_status
    signals:
      thrust:       {start: 0,  length: 16, scale: 0.0001, invalid_raw: 65535}
      hover_thrust: {start: 16, length: 16, scale: 0.0001, invalid_raw: 65535}
      hte_valid:    {start: 32, length: 1}
  vehicle_status:
    direction: in
    id: 0x105
    dlc: 8
    period: 0.1
    group: vehicle_status
    signals:
      armed:              {start: 0,  length: 1}
      climb_rate_control: {start: 1,  length: 1}
      vz_setpoint_valid:  {start: 2,  length: 1}
      in_transition:      {start: 3,  length: 1}
      airspeed_valid:     {start: 4,  length: 1}
      takeoff_state:      {start: 8,  length: 4}
      vehicle_type:       {start: 12, length: 4}
      vz_setpoint:        {start: 16, length: 16, signed: true, scale: 0.001, invalid_raw: -32768}
      airspeed:           {start: 32, length: 16, scale: 0.01, invalid_raw: 65535}

  land_state:
    direction: out
    description: Detector states, the conditions behind them and which input groups are lost.
    id: 0x180
    dlc: 8
    period: 1.0             # sent on every change of a state, and at this period otherwise
    send: on_change
    signals:
      ground_contact:   {start: 0,  length: 1,  source: state.ground_contact}
      maybe_landed:     {start: 1,  length: 1,  source: state.maybe_landed}
      landed:           {start: 2,  length: 1,  source: state.landed}
      freefall:         {start: 3,  length: 1,  source: state.freefall}
      in_ground_effect: {start: 4,  length: 1,  source: state.in_ground_effect}
      disarm_request:   {start: 5,  length: 1,  source: state.disarm_request}
      conditions:       {start: 8,  length: 16, source: conditions}
      lost_groups:      {start: 24, length: 16, source: node.lost_groups}
      disarm_waits:     {start: 40, length: 16, source: node.disarm_waits, description: required input groups never received since start-up (auto-disarm waits for them; spec/inputs.yaml optional)}
      counter:          {start: 56, length: 8,  source: counter}
  disarm:
    direction: out
    description: Disarm request, sent once when disarm_request rises.
    id: 0x181
    dlc: 2
    send: on_rising(state.disarm_request)
    signals:
      reason:  {start: 0, length: 8, source: const.1, values: {landed: 1}}
      counter: {start: 8, length: 8, source: counter}
  node_status:
    direction: out
    description: Frame counters of the node's CAN reception.
    id: 0x182
    dlc: 8
    period: 1.0
    send: periodic
    signals:                 # counters wrap around; a reader takes differences
      rx_frames:         {start: 0,  length: 16, source: node.rx_frames}
      rejected_dlc:      {start: 16, length: 8,  source: node.rejected_dlc}
      rejected_unknown:  {start: 24, length: 8,  source: node.rejected_unknown}
      rejected_rtr:      {start: 32, length: 8,  source: node.rejected_rtr}
      rejected_error:    {start: 40, length: 8,  source: node.rejected_error}
      rejected_range:    {start: 48, length: 8,  source: node.rejected_range}
      rejected_invalid:  {start: 56, length: 8,  source: node.rejected_invalid}
  node_health:
    direction: out
    description: Uptime and fault counters of the node.
    id: 0x183
    dlc: 8
    period: 1.0
    send: periodic
    signals:
      uptime:            {start: 0,  length: 32, source: node.uptime_s, unit: s}
      lost_groups:       {start: 32, length: 16, source: node.lost_groups}
      bus_errors:        {start: 48, length: 8,  source: node.bus_errors}
      time_faults:       {start: 56, length: 8,  source: node.time_faults}
  node_e2e:
    direction: out
    description: End-to-end checks of protected input frames, by cause (all zero while no input frame is protected).
    id: 0x184
    dlc: 8
    period: 1.0
    send: periodic
    signals:
      e2e_accepted:          {start: 0,  length: 16, source: node.e2e_accepted}
      e2e_lost:              {start: 16, length: 16, source: node.e2e_lost, description: frames the counter shows missing before an accepted one}
      rejected_e2e_crc:      {start: 32, length: 8,  source: node.rejected_e2e_crc, description: corrupted or of another data ID}
      rejected_e2e_repeated: {start: 40, length: 8,  source: node.rejected_e2e_repeated}
      rejected_e2e_sequence: {start: 48, length: 8,  source: node.rejected_e2e_sequence, description: backwards (reordered or replayed) or too many lost}
      rejected_e2e_counter:  {start: 56, length: 8,  source: node.rejected_e2e_counter, description: counter 15 which no sender sends}

# Parameter protocol: read and tune the detector's parameters over CAN without reflashing
# (landparam; runtime/linux/param_proto.c). A request names a parameter by index
# (0.. in spec/params.yaml order) with `check`, the low byte of the CRC-32 of its name, so
# a tool built from another spec cannot change the wrong parameter; or by the CRC-32 of
# the name (get_by_name). A set goes through the detector's own validation (range,
# integer, every cross-parameter rule), only while the vehicle is known to be disarmed
# (a fresh vehicle_status saying so), and only with a parameter store to persist it in
# (landd --param-store): a set can never make the node disarm, and a value in effect
# survives a restart. Every request gets one reply: the value in effect, or the refusal;
# except from a node that cannot transmit (a listen-only link): it serves no request, sets
# nothing and saves nothing (runtime/node/param_proto.h).
# Secured sets (docs/security.md): `secure:` with set_request and set_reply, each {key_id,
# mac_bits, freshness_bits, window, placement: following, auth_id}. A node without a key
# (landd --key-store, provisioned with landd --provision-key or landtools key provision)
# refuses every set (no_key) and otherwise runs as before; gets stay open.
# Layout (classic CAN, 8 bytes, little endian): request op|seq|index|check|arg (float32
# value for set, uint32 name CRC for get_by_name); reply op|seq|index|status|value (float32).
param_protocol:
  request: 0x1A0
  reply: 0x1A1
  ops: {get: 1, get_by_name: 2, set: 3}
  status:                       # reply status: 0 ok, else why the request was refused
    ok: 0
    unknown_index: 1
    unknown_name: 2
    name_check: 3               # check byte does not match the parameter's name: another spec
    not_finite: 4
    out_of_range: 5
    not_integer: 6
    not_disarmed: 7             # set while the vehicle is armed or its state is unknown
    no_store: 8                 # set without --param-store: it would not survive a restart
    store_failed: 9             # the store could not be written: nothing changed
    bad_request: 10             # unknown op or wrong length
    no_key: 11                  # a secured set on a node with no key provisioned (docs/security.md)
  rule_base: 32                 # refused by cross-parameter rule i (spec/params.yaml order): rule_base + i
  secure:                       # each set request and its reply followed by an authentication frame
    set_request: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, auth_id: 0x1A2}
    set_reply:   {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, auth_id: 0x1A3}
