duration: 0x10
physics_dt: 1e-3
control_dt: +.001
gravity: -9.81
output: {dt: .01}
