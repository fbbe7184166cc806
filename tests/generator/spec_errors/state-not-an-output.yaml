file: vehicles/mc.yaml
replace: |2
    - timer: minimum_thrust_long
with: |2
    - state: minimum_thrust_long
expect: 'spec/vehicles/mc.yaml:{line}:12: elements.minimum_thrust_long: a ''state'' must be listed in spec/landd.yaml outputs.states (or be a ''timer'')'
