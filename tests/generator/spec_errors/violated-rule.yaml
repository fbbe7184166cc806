file: params.yaml
replace: |2
      default: 0.3
      min: 0.1
with: |2
      default: 0.2
      min: 0.1
lines:
  at: |2
        check: MPC_LAND_CRWL > LNDMC_Z_VEL_MAX
expect: 'spec/params.yaml:{at}:12: rules[0].check: the defaults violate rule ''crawl_faster_than_zvel'' (MPC_LAND_CRWL > LNDMC_Z_VEL_MAX): MPC_LAND_CRWL must be larger than LNDMC_Z_VEL_MAX, or a crawling descent looks like standing still'
