file: params.yaml
replace: |2
      default: 0.25
with: |2
      default: fast
expect: 'spec/params.yaml:{line}:14: parameters.LNDMC_Z_VEL_MAX.default: expected a number, got ''fast'''
