file: frames.yaml
replace: 'id: 0x101'
with: 'id: 0x0100'
lines:
  other: |2
      local_velocity:
expect: 'spec/frames.yaml:{line}:9: frames.distance.id: CAN ID 0x100 (standard) is already used by frame local_velocity (line {other})'
