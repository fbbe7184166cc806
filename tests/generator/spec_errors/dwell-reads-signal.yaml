file: vehicles/mc.yaml
replace: |2
      rise: FREEFALL_TIME
with: |2
      rise: FREEFALL_TIME * thrust
expect: 'spec/vehicles/mc.yaml:{line}:11: elements.freefall.rise: a dwell time must not depend on signals that can be lost (thrust)'
