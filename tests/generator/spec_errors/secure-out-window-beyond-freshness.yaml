file: frames.yaml
replace: '    send: on_rising(state.disarm_request)'
with: |2-
      send: on_rising(state.disarm_request)
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 8, window: 256, placement: in_frame}
expect: 'spec/frames.yaml:{line+1}:66: frames.disarm.secure.window: expected 1..255 (below 2^freshness_bits: the truncated value must say where it is), got 256'
