file: frames.yaml
replace: 'dlc: 3'
with: 'dlc: 9'
expect: 'spec/frames.yaml:{line}:10: frames.distance.dlc: expected 0..8 bytes (up to 64 needs fd: true), got 9'
