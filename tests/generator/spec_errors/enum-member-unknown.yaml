file: vehicles/mc.yaml
replace: takeoff_state == takeoff_state.rampup
with: takeoff_state == takeoff_state.ramp
expect: 'spec/vehicles/mc.yaml:{line}:144: elements.in_ground_effect.set: ''takeoff_state.ramp'': takeoff_state has no member ''ramp'''
