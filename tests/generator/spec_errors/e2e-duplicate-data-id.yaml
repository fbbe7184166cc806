# Two edits, each anchored in its own frame: a frame a user adds between them (as the
# worked example adds landing_gear before land_state) must not break the case.
file: frames.yaml
replace: "    group: vehicle_status\n"
with: "    group: vehicle_status\n    e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 6}\n"
more:
  - replace: "  land_state:\n    direction: out\n"
    with: "  land_state:\n    direction: out\n    e2e: {data_id: 0x0105, crc_byte: 6, counter_byte: 5}\n"
lines: {second: 'e2e: {data_id: 0x0105, crc_byte: 6'}
expect: 'spec/frames.yaml:{second}:20: frames.land_state.e2e.data_id: data ID 0x0105 already protects frame vehicle_status: each protected frame needs its own, or one could pass for the other'
