file: params.yaml
replace: |2-
      default: 1.0
      min: 0.1
      max: 10.0
      description: Total
with: |2-
      default: [1.0
      min: 0.1
      max: 10.0
      description: Total
expect: 'spec/params.yaml:{line+1}:8: <yaml>: YAML syntax: did not find expected '','' or '']'''
