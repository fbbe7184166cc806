file: vehicles/common.yaml
replace: '    on_lost: false             # arming unknown'
with: '    on_lost: maybe             # arming unknown'
expect: 'spec/vehicles/common.yaml:{line}:14: elements.disarmed.on_lost: expected true or false, got ''maybe'''
