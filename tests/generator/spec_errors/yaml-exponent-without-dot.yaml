file: frames.yaml
replace: 'backup_step: 0.05'
with: 'backup_step: 5e-2'
expect: 'spec/frames.yaml:{line}:16: node.backup_step: expected a number, got ''5e-2'' (YAML reads a number with an exponent but no ''.'' as text: write 5.0e-2)'
