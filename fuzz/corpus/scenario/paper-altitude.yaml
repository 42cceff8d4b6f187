# Paper, section 4.1 (Table 1, Fig. 5): altitude control under a ceiling at 5 m.
# The vehicle climbs from the ground to 4.98 m, then to 5 m at t = 10 s. No force control.
name: paper-altitude
description: "Table 1 / Fig. 5: climb to 4.98 m, then to 5 m at 10 s, ceiling at 5 m"
duration: 20.0        # s
physics_dt: 0.001     # s
control_dt: 0.001     # s
output:
  dt: 0.001           # s
vehicle:
  mass: 1.0                       # kg (paper)
  arm_length: 0.25                # m (paper)
  inertia: [0.0128, 0.0128, 0.0232]   # kg m^2 (not in the paper: see docs/scenario-format.md)
  yaw_moment_coefficient: 0.0383  # m (not in the paper: see docs/scenario-format.md)
environment:
  surface:
    distance: 5.0        # m (paper)
    stiffness: 1000.0  # N/m (the paper gives k_e only for section 4.2; the same ceiling)
    damping: 0.0       # N s/m (a pure spring, as eq. 11)
controller:
  derivative: error    # eq. (5)-(6) read literally: the 10 s reference step kicks
  altitude: {kp: 20.0, ki: 0.0, kd: 8.0}
  roll: {kp: 10.0, ki: 0.0, kd: 4.0}
  pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
  yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
force_control:
  mode: none
references:
  z:
    initial: 4.98      # m
    changes:
      - {time: 10.0, value: 5.0}   # s, m
  roll: 0.0
  pitch: 0.0
  yaw: 0.0
initial:
  position: [0.0, 0.0, 0.0]   # m: on the ground, at rest, level
