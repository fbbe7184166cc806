file: frames.yaml
replace: '    group: vehicle_status'
with: |2-
      group: vehicle_status
      e2e: {data_id: 0x0105, crc_byte: 5, counter_byte: 6}
lines: {airspeed: '      airspeed: '}
expect: 'spec/frames.yaml:{airspeed}:7: frames.vehicle_status.signals.airspeed: bits 32..47 overlap the E2E CRC (bits 40..47) at bit 40'
