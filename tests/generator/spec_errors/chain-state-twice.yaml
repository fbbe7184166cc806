file: vehicles/mc.yaml
replace: 'chain: [maybe_landed, landed]'
with: 'chain: [landed, maybe_landed, landed]'
expect: 'spec/vehicles/mc.yaml:{line}:8: chain: each state at most once: landed is listed more than once'
