file: landd.yaml
replace: 'default_vehicle: mc'
with: 'default_vehicle: blimp'
expect: 'spec/landd.yaml:{line}:18: default_vehicle: unknown vehicle ''blimp'' (defined: fw, mc, mc_px4v1_10, mc_px4v1_11, mc_px4v1_12, mc_px4v1_9, vtol, vtol_px4v1_11)'
