# issue 12: expr nested too deep
file: vehicles/mc.yaml
replace: 'expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX'
with: 'expr: ((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((norm(vx, vy))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))) <= LNDMC_XY_VEL_MAX'
expect: 'spec/vehicles/mc.yaml:{line}:75: elements.no_horizontal_movement.expr: nested deeper than 64 levels'
