file: vehicles/mc.yaml
replace: 'expr: "thrust <= (climb_rate_control'
with: 'expr: "maybe_landed and thrust <= (climb_rate_control'
lines:
  at: |2
      - state: maybe_landed
expect: 'spec/vehicles/mc.yaml:{at}:12: elements.maybe_landed: dependency cycle: maybe_landed -> maybe_landed_request -> minimum_thrust -> maybe_landed (break it with prev())'
