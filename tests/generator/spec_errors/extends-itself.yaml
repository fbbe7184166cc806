# issue 12: extends itself
file: vehicles/mc.yaml
replace: 'extends: common

  '
with: 'extends: mc

  '
expect: 'spec/vehicles/mc.yaml:{line}:10: extends: extends cycle: mc -> mc'
