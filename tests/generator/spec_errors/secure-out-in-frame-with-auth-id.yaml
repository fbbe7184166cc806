file: frames.yaml
replace: '    send: on_rising(state.disarm_request)'
with: |2-
      send: on_rising(state.disarm_request)
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 8, window: 255, placement: in_frame, auth_id: 0x18A}
expect: 'spec/frames.yaml:{line+1}:92: frames.disarm.secure.auth_id: placement: in_frame sends no authentication frame: remove auth_id'
