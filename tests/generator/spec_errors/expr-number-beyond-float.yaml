# issue 12: expr number beyond float
file: vehicles/mc.yaml
replace: 'expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX'
with: 'expr: norm(vx, vy) <= 1e999'
expect: 'spec/vehicles/mc.yaml:{line}:27: elements.no_horizontal_movement.expr: not a finite number'
