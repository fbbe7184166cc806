file: params.yaml
replace: |2
      unit: m/s
      default: 1.5
with: |2
      unit: m/s
expect: 'spec/params.yaml:{line-2}:5: parameters.LNDMC_XY_VEL_MAX.default: missing required key'
