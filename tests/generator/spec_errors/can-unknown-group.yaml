file: frames.yaml
replace: 'group: distance'
with: 'group: distanse'
expect: 'spec/frames.yaml:{line}:12: frames.distance.group: unknown input group ''distanse'' (spec/inputs.yaml defines: {groups})'
