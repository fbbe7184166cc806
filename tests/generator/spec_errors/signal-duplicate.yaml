file: inputs.yaml
replace: '      wz: {'
with: '      wx: {'
expect: 'spec/inputs.yaml:{line}:7: wx: duplicate key (first at line {line-2})'
