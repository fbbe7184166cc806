file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 7}
expect: 'spec/frames.yaml:{line+1}:55: frames.vehicle_status.e2e.counter_byte: the counter needs a byte of its own: byte 7 is the CRC'
