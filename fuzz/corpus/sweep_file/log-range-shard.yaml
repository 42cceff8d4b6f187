# quadforce sweep: every run of it is defined here. `quadforce sweep THIS_FILE` repeats
# it (the same results.csv, byte for byte); see docs/sweeps.md.
sweep_version: 1
params:  # the first list or range varies slowest; run r = point r / samples, draw r % samples
  - key: "duration"
    spec: "1:2:3:log"
samples: 1
seed: 0
shard: "1/2"
# The base scenario resolved, for reading (every key; checked against base below).
scenario:
  # quadforce scenario: every key resolved; SI units; see docs/scenario-format.md
  name: paper-altitude
  description: "Table 1 / Fig. 5: climb to 4.98 m, then to 5 m at 10 s, ceiling at 5 m"
  duration: 20  # s
  physics_dt: 0.001  # s, RK4 step
  control_dt: 0.001  # s, a multiple of physics_dt
  gravity: 9.81  # m/s^2
  output:
    dt: 0.001  # s, trajectory sample period
  vehicle:
    mass: 1  # kg
    arm_length: 0.25  # m
    inertia: [0.0128, 0.0128, 0.0232]  # Ixx, Iyy, Izz in kg m^2
    yaw_moment_coefficient: 0.0383  # m, C of eq. (2)
    tool_offset: [0, 0, 0]  # body x, y, z in m
    rotor:
      thrust_min: ~  # N, null = none
      thrust_max: ~  # N, null = none
      time_constant: 0  # s, 0 = no lag
  environment:
    surface:
      distance: 5  # m
      stiffness: 1000  # N/m
      damping: 0  # N s/m
      yaw_friction_coefficient: 0  # m
      yaw_friction_rate_scale: 0.1  # rad/s
  controller:
    derivative: error
    altitude: {kp: 20, ki: 0, kd: 8, integral_limit: ~}
    roll: {kp: 10, ki: 0, kd: 4, integral_limit: ~}
    pitch: {kp: 10, ki: 0, kd: 4, integral_limit: ~}
    yaw: {kp: 20, ki: 0, kd: 4, integral_limit: ~}
  force_control:
    mode: none
    filter:
      a: 1  # N s^2/m
      b: 400  # N s/m
      k: 1  # N/m
      discretisation: exact_zoh
    correction_sign: raise_on_deficit
    engage:
      mode: on_contact
      threshold: 0  # N
      time: 0  # s
    correction_limits:
      min: ~  # m, null = none
      max: ~  # m, null = none
    assumed_ceiling:
      height: 5  # m
      stiffness: 1000  # N/m
  references:
    z:
      initial: 4.98  # m
      changes:
        - {time: 10, value: 5, ramp: 0}
    roll: 0  # rad
    pitch: 0  # rad
    yaw: 0  # rad
    force: 0  # N
  initial:
    position: [0, 0, 0]  # world x, y, z in m
    velocity: [0, 0, 0]  # world x, y, z in m/s
    attitude: [0, 0, 0]  # roll, pitch, yaw in rad
    body_rates: [0, 0, 0]  # body p, q, r in rad/s
  envelope:
    max_distance: 1000  # m
    max_speed: 100  # m/s
    max_body_rate: 100  # rad/s
    max_tilt: 1.3962634015954636  # rad
# What each run loads: base.text, then base.overrides and the run's own values as --set.
base:
  origin: "scenarios/paper-altitude.yaml (built-in)"
  default_name: "paper-altitude"
  overrides: []
  text: |2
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
