file: frames.yaml
replace: |-
  {start: 32, length: 16, scale: 0.01, invalid_raw: 65535}

    land_state:
      direction: out
with: |-
  {start: 32, length: 16, scale: 0.01, invalid_raw: 65535}
      e2e: {data_id: 0x0105, crc_byte: 7, counter_byte: 6}

    land_state:
      direction: out
      e2e: {data_id: 0x0105, crc_byte: 6, counter_byte: 5}
lines: {second: 'e2e: {data_id: 0x0105, crc_byte: 6'}
expect: 'spec/frames.yaml:{second}:20: frames.land_state.e2e.data_id: data ID 0x0105 already protects frame vehicle_status: each protected frame needs its own, or one could pass for the other'
