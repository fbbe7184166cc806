file: inputs.yaml
replace: 'valid_by: v_z_valid, description: Down'
with: 'valid_by: hte_valid, description: Down'
expect: 'spec/inputs.yaml:{line}:79: groups.local_velocity.signals.vz.valid_by: expected a bool signal of the same group'
