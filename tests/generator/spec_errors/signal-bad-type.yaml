file: inputs.yaml
replace: 'ax: {type: float'
with: 'ax: {type: double'
expect: 'spec/inputs.yaml:{line}:18: groups.acceleration.signals.ax.type: expected float, bool or enum, got ''double'''
