file: vehicles/mc.yaml
replace: 'expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX'
with: 'expr: hypot(vx, vy) <= LNDMC_XY_VEL_MAX'
expect: 'spec/vehicles/mc.yaml:{line}:11: elements.no_horizontal_movement.expr: unknown function ''hypot'' (known: abs, max, min, norm, ok, prev, radians)'
