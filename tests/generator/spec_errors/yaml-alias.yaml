# issue 12: yaml alias
file: vehicles/mc.yaml
replace: 'description: Multicopter (and a VTOL in hover)'
with: 'description: &d Multicopter

  abstract: *d'
expect: 'spec/vehicles/mc.yaml:{line}:14: <yaml>: YAML anchor &d: anchors are not allowed in the spec; write the value out'
