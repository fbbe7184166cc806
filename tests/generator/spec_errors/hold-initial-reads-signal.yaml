file: vehicles/mc.yaml
replace: |2
      initial: MPC_THR_HOVER
with: |2
      initial: thrust
expect: 'spec/vehicles/mc.yaml:{line}:14: elements.hover_estimate.initial: a hold''s initial value must not read signals'
