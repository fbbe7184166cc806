file: landd.yaml
replace: 'default_vehicle: mc'
with: 'default_vehicle: blimp'
expect: 'spec/landd.yaml:{line}:18: default_vehicle: unknown vehicle ''blimp'' (defined: {vehicles})'
