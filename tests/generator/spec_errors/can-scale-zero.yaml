file: frames.yaml
replace: 'vx:         {start: 0,  length: 16, signed: true, scale: 0.01,'
with: 'vx:         {start: 0,  length: 16, signed: true, scale: 0,'
expect: 'spec/frames.yaml:{line}:64: frames.local_velocity.signals.vx.scale: expected a non-zero scale'
