# issue 12: let doubling
file: vehicles/mc.yaml
replace: '  - let: vz_limit

  '
with: "  - let: dbl_0\n    expr: LNDMC_Z_VEL_MAX\n  - let: dbl_1\n    expr: dbl_0 + dbl_0\n  - let: dbl_2\n    expr: dbl_1 + dbl_1\n  - let: dbl_3\n    expr: dbl_2 + dbl_2\n  - let: dbl_4\n    expr: dbl_3 + dbl_3\n  - let: dbl_5\n    expr: dbl_4 + dbl_4\n  - let: dbl_6\n    expr: dbl_5 + dbl_5\n  - let: dbl_7\n    expr: dbl_6 + dbl_6\n  - let: dbl_8\n    expr: dbl_7 + dbl_7\n  - let: dbl_9\n    expr: dbl_8 + dbl_8\n  - let: dbl_10\n    expr: dbl_9 + dbl_9\n  - let: dbl_11\n    expr: dbl_10 + dbl_10\n  - let: dbl_12\n    expr: dbl_11 + dbl_11\n  - let: dbl_13\n    expr: dbl_12 + dbl_12\n  - let: vz_limit\n"
expect: 'spec/vehicles/mc.yaml:{line+23}:11: elements.dbl_11.expr: with the lets it reads written out, 4095 nodes nested 12 deep; at most 4000 nodes and 150 levels (read fewer lets, or a hold)'
