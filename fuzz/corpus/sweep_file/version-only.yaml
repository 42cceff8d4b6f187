sweep_version: 1
