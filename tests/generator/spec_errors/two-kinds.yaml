file: vehicles/mc.yaml
replace: |2
    - condition: no_rotation
with: |2
    - condition: no_rotation
      timer: spin
expect: 'spec/vehicles/mc.yaml:{line-1}:5: elements[{element}]: expected exactly one of let, condition, timer, state, hold, filter'
