file: inputs.yaml
replace: |2-
      timeout: 0.5
      description: Body angular rate
with: |2-
      timeout: 0
      description: Body angular rate
expect: 'spec/inputs.yaml:{line}:14: groups.angular_rate.timeout: expected seconds in (0, 3600], got 0'
