file: frames.yaml
replace: '    send: on_change'
with: |2-
      send: on_change
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, auth_id: 0x181}
expect: 'spec/frames.yaml:{line+1}:105: frames.land_state.secure.auth_id: CAN ID 0x181 is already used by disarm'
