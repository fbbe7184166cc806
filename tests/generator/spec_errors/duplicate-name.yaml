file: vehicles/mc.yaml
replace: |2
    - timer: minimum_thrust_long
with: |2
    - timer: no_horizontal_movement
expect: 'spec/vehicles/mc.yaml:{line}:12: elements.no_horizontal_movement: duplicate name (already a flag)'
