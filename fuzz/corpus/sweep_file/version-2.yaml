sweep_version: 2
params: []
