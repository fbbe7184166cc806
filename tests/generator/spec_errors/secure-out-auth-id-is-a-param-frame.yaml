file: frames.yaml
replace: '    send: on_change'
with: |2-
      send: on_change
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, auth_id: 0x1A0}
lines:
  request: '  request: 0x1A0'
expect: 'spec/frames.yaml:{request}:12: param_protocol.request: CAN ID 0x1A0 is already used by frame land_state_auth (frames.land_state.secure)'
