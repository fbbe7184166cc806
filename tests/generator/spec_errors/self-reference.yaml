file: vehicles/mc.yaml
replace: |2-
    - condition: in_descend
      expr: climb_rate_control and
with: |2-
    - condition: in_descend
      expr: in_descend and climb_rate_control and
expect: 'spec/vehicles/mc.yaml:{line}:11: elements.in_descend.expr: ''in_descend'' reads itself; use prev(in_descend) for the previous step''s value'
