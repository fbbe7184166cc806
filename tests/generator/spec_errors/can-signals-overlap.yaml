file: frames.yaml
replace: 'dist_sensor_fitted: {start: 17, length: 1}'
with: 'dist_sensor_fitted: {start: 16, length: 1}'
expect: 'spec/frames.yaml:{line}:7: frames.distance.signals.dist_sensor_fitted: bits 16..16 overlap dist_bottom_valid (bits 16..16) at bit 16'
