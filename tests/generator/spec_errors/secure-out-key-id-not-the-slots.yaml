file: frames.yaml
replace: '    send: on_rising(state.disarm_request)'
with: |2-
      send: on_rising(state.disarm_request)
      secure: {key_id: 2, mac_bits: 32, freshness_bits: 8, window: 255, placement: in_frame}
expect: 'spec/frames.yaml:{line+1}:22: frames.disarm.secure.key_id: key ID 2, but the node''s key slot holds key ID 1 (param_protocol.secure): one key per node'
