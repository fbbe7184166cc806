file: frames.yaml
replace: '    send: on_change'
with: |2-
      send: on_change
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, auth_id: 0x18A, algorithm: hmac}
expect: 'spec/frames.yaml:{line+1}:112: frames.land_state.secure.algorithm: unknown key ''algorithm'' (expected one of: key_id, mac_bits, freshness_bits, window, placement, auth_id)'
