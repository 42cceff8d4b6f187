{duration: 1, physics_dt: 0.001, control_dt: 0.002, output: {dt: 0.01}, vehicle: {mass: 2, inertia: [1, 1, 2]}}
