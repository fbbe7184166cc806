# issue 12: expr divides by zero
file: vehicles/mc.yaml
replace: 'expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX'
with: 'expr: norm(vx, vy) / (2 - 2) <= LNDMC_XY_VEL_MAX'
expect: 'spec/vehicles/mc.yaml:{line}:29: elements.no_horizontal_movement.expr: divides by zero (the divisor is always 0)'
