file: frames.yaml
replace: |2
    distance:
      direction: in
with: |2
    local_velocity_again:
      direction: in
      id: 0x10F
      dlc: 8
      period: 0.01
      group: local_velocity
      signals:
        vx:         {start: 0,  length: 16, signed: true, scale: 0.01, invalid_raw: -32768}
        vy:         {start: 16, length: 16, signed: true, scale: 0.01, invalid_raw: -32768}
        vz:         {start: 32, length: 16, signed: true, scale: 0.01, invalid_raw: -32768}
        z_deriv:    {start: 48, length: 13, signed: true, scale: 0.01, invalid_raw: -4096}
        v_xy_valid: {start: 61, length: 1}
        v_z_valid:  {start: 62, length: 1}
        z_valid:    {start: 63, length: 1}
    distance:
      direction: in
expect: 'spec/frames.yaml:{line+5}:12: frames.local_velocity_again.group: input group local_velocity is already carried by frame local_velocity: one input frame per group'
