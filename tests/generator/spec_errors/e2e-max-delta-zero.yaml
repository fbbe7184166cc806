file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 6, max_delta: 0}
expect: 'spec/frames.yaml:{line+1}:69: frames.vehicle_status.e2e.max_delta: expected 1..14, got 0'
