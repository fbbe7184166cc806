file: frames.yaml
replace: |2-
      dlc: 2
      send: on_rising(state.disarm_request)
      signals:
        reason:  {start: 0, length: 8, source: const.1, values: {landed: 1}}
        counter: {start: 8, length: 8, source: counter}
with: |2-
      dlc: 1
      send: on_rising(state.disarm_request)
      e2e: {data_id: 0x0181, crc_byte: 0, counter_byte: 1}
      signals:
        reason:  {start: 0, length: 8, source: const.1, values: {landed: 1}}
expect: 'spec/frames.yaml:{line}:10: frames.disarm.dlc: a protected frame needs at least 2 bytes (a CRC and a counter), got 1'
