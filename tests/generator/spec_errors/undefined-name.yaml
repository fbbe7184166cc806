file: vehicles/mc.yaml
replace: 'expr: norm(vx, vy) <= LNDMC_XY_VEL_MAX'
with: 'expr: norm(vx, vy) <= LNDMC_XY_VELMAX'
expect: 'spec/vehicles/mc.yaml:{line}:27: elements.no_horizontal_movement.expr: undefined name ''LNDMC_XY_VELMAX'''
