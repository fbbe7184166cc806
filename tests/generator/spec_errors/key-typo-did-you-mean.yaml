# issue 12: key typo did you mean
file: vehicles/common.yaml
replace: '    set: COM_DISARM_LAND'
with: '    sett: COM_DISARM_LAND'
expect: 'spec/vehicles/common.yaml:{line}:5: elements.disarm_request.sett: unknown key ''sett'', did you mean ''set''?'
