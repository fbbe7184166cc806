file: vehicles/mc.yaml
replace: 'when: not prev(in_descend) or hte_recent'
with: 'when: not prev(in_descend) or prev(hover_estimate) > 0'
expect: 'spec/vehicles/mc.yaml:{line}:11: elements.hte_in_use.when: prev() needs a condition, timer or state; ''hover_estimate'' is a hold'
