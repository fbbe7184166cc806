file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 6, profile: 5}
expect: 'spec/frames.yaml:{line+1}:58: frames.vehicle_status.e2e.profile: unknown key ''profile'' (expected one of: data_id, crc_byte, counter_byte, counter_nibble, max_delta)'
