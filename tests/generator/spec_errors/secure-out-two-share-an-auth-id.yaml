file: frames.yaml
replace: '    send: on_change'
with: |2-
      send: on_change
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, auth_id: 0x18A}
more:
  - replace: '    send: on_rising(state.disarm_request)'
    with: |2-
          send: on_rising(state.disarm_request)
          secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 1000, placement: following, auth_id: 0x18A}
lines:
  second: '    secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 1000,'
expect: 'spec/frames.yaml:{second}:104: frames.disarm.secure.auth_id: CAN ID 0x18A is already used by frames.land_state.secure'
