file: inputs.yaml
replace: |2-
      timeout: 0.5
      description: Body angular rate
with: |2-
      timeout: 0.5
      optional: maybe
      description: Body angular rate
expect: 'spec/inputs.yaml:{line}:15: groups.angular_rate.optional: expected true or false, got ''maybe'''
