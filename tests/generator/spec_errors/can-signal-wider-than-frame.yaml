file: frames.yaml
replace: 'dist_bottom:        {start: 0,  length: 16'
with: 'dist_bottom:        {start: 12, length: 16'
expect: 'spec/frames.yaml:{line}:7: frames.distance.signals.dist_bottom: bits 12..27 do not fit in the 24-bit payload (dlc 3)'
