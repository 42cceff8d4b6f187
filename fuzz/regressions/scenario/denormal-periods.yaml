duration: 1e-300
physics_dt: 5e-324
control_dt: 5e-324
output: {dt: 5e-324}
