file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x10105, crc_byte: 7, counter_byte: 6}
expect: 'spec/frames.yaml:{line+1}:20: frames.vehicle_status.e2e.data_id: expected a 16-bit data ID 0..0xFFFF, got 65797'
