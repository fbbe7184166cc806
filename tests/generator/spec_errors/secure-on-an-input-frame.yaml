file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      secure: {key_id: 1, mac_bits: 32, freshness_bits: 8, window: 255, placement: in_frame}
expect: 'spec/frames.yaml:{line+1}:5: frames.vehicle_status.secure: input frames are not secured: every sender would need the key (docs/security.md, threat model); secure: is for output frames'
