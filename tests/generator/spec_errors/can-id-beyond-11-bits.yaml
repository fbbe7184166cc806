file: frames.yaml
replace: 'id: 0x101'
with: 'id: 0x800'
expect: 'spec/frames.yaml:{line}:9: frames.distance.id: expected an 11-bit identifier 0..0x7FF (or extended: true), got 2048'
