file: frames.yaml
replace: '    send: on_rising(state.disarm_request)'
with: |2-
      send: on_rising(state.disarm_request)
      secure: {key_id: 1, mac_bits: 48, freshness_bits: 8, window: 255, placement: in_frame}
expect: 'spec/frames.yaml:{line+1}:82: frames.disarm.secure.placement: in_frame needs 8 free payload bytes (key ID, 8-bit freshness, 48-bit MAC) but frame disarm uses 2 of 8 payload bytes (dlc): use placement: following'
