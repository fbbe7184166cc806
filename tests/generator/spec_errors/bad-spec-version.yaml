file: landd.yaml
replace: 'spec_version: 1'
with: 'spec_version: one'
expect: 'spec/landd.yaml:{line}:15: spec_version: expected an integer 1..2147483647 (a C int), got ''one'''
