file: inputs.yaml
replace: '      wx: {type: float'
with: '      on: {type: float'
expect: 'spec/inputs.yaml:{line}:7: on: YAML reads the key ''on'' as true, not as a name: quote it (''on'') or choose another name'
