file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x0105, crc_byte: 8, counter_byte: 6}
expect: 'spec/frames.yaml:{line+1}:38: frames.vehicle_status.e2e.crc_byte: expected a byte index 0..7 (dlc 8), got 8'
