file: vehicles/mc.yaml
replace: 'expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX'
with: 'expr: norm(vx, vy) + LNDMC_XY_VEL_MAX'
expect: 'spec/vehicles/mc.yaml:{line}:24: elements.no_horizontal_movement.expr: expected a flag, got a number'
