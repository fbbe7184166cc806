file: vehicles/mc.yaml
replace: |2
    - state: freefall
with: |2
    - timer: freefall
expect: 'spec/vehicles/mc.yaml:{line}:12: elements.freefall: an output state must be a ''state'', not a ''timer'''
