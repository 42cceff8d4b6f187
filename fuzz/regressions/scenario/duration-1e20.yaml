duration: 1e20
physics_dt: 0.001
control_dt: 0.001
