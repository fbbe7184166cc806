file: landd.yaml
replace: 'spec_version: 1'
with: 'spec_version: one'
expect: 'spec/landd.yaml:{line}:15: spec_version: expected a positive integer, got ''one'''
