file: frames.yaml
replace: |2-
      send: on_change
      signals:
with: |2-
      send: on_change
      e2e: {data_id: 0x0180, crc_byte: 5, counter_byte: 6}
      signals:
        e2e_crc:          {start: 52, length: 4,  source: counter}
lines: {sig: '      e2e_crc:   '}
expect: 'spec/frames.yaml:{sig}:7: frames.land_state.signals.e2e_crc: e2e_crc is the name of the protection''s own field in the DBC: rename the signal'
