file: frames.yaml
replace: '    send: on_change'
with: |2-
      send: on_change
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: in_frame}
expect: 'spec/frames.yaml:{line+1}:85: frames.land_state.secure.placement: in_frame needs 8 free payload bytes (key ID, 24-bit freshness, 32-bit MAC) but frame land_state uses 8 of 8 payload bytes (dlc): use placement: following'
