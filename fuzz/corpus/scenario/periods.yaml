duration: 1
physics_dt: 0.0003
control_dt: 0.0009
output: {dt: 0.00090000001}
