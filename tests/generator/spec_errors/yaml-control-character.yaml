file: vehicles/mc.yaml
replace: '    expr: prev(landed)'
with: "    expr: prev(landed)\x07"
expect: 'spec/vehicles/mc.yaml:{line}:23: <yaml>: YAML: character #x0007: control characters are not allowed'
