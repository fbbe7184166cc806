file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 6, counter_nibble: middle}
expect: "spec/frames.yaml:{line+1}:74: frames.vehicle_status.e2e.counter_nibble: expected low or high, got 'middle'"
