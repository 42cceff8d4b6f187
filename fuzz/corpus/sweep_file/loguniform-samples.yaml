# quadforce sweep: every run of it is defined here. `quadforce sweep THIS_FILE` repeats
# it (the same results.csv, byte for byte); see docs/sweeps.md.
sweep_version: 1
params:  # the first list or range varies slowest; run r = point r / samples, draw r % samples
  - key: "environment.surface.stiffness"
    spec: "loguniform:100:100000"
samples: 3
seed: 7
shard: null
results:  # of the results file beside this one: every run in it or not, its rows after
          # the header, the CRC-32 (zlib) of its bytes (to notice damage, not a signature)
  complete: true
  rows: 3
  crc32: "e0c1c57b"
# The base scenario resolved, for reading (every key; checked against base below).
scenario:
  # quadforce scenario: every key resolved; SI units; see docs/scenario-format.md
  name: paper-force
  description: "Table 2 / Fig. 6: 5 N on a 1000 N/m ceiling through Q(s) = 1/(s^2+400s+1), then a yaw turn"
  duration: 0.1  # s
  physics_dt: 0.001  # s
  control_dt: 0.001  # s
  gravity: 9.81  # m/s^2
  output:
    dt: 0.001  # s
  vehicle:
    mass: 1  # kg
    arm_length: 0.25  # m
    inertia: [0.0128, 0.0128, 0.0232]  # Ixx, Iyy, Izz in kg m^2
    yaw_moment_coefficient: 0.0383  # m
    tool_offset: [0, 0, 0]  # body x, y, z in m
    rotor:
      thrust_min: ~  # N, null = none
      thrust_max: ~  # N, null = none
      time_constant: 0  # s
  environment:
    surface:
      normal: [0, 0, -1]  # x, y, z in the world frame in 1
      distance: 5  # m
      stiffness: 1000  # N/m
      damping: 0  # N s/m
      yaw_friction_coefficient: 0  # m
      yaw_friction_rate_scale: 0.1  # rad/s
  controller:
    kind: paper
    derivative: error
    altitude: {kp: 30, ki: 0.1, kd: 30, integral_limit: ~}
    roll: {kp: 10, ki: 0, kd: 4, integral_limit: ~}
    pitch: {kp: 10, ki: 0, kd: 4, integral_limit: ~}
    yaw: {kp: 20, ki: 0, kd: 4, integral_limit: ~}
  force_control:
    mode: force_error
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
    hybrid:
      search_range: 0.05  # m
      approach_speed: 0.5  # m/s
      contact_speed: 0.04  # m/s
      braking_distance: 0.5  # m
      force_ramp: 0.3  # s
      residual_time_constant: 1  # s
      estimation_window: 0.05  # s
      damping_ratio: 1  # 1
      stiffness: online
  sensors:
    model: ideal
  references:
    z:
      initial: 4.98  # m
      changes:
        - {time: 10, value: 5, ramp: 0}
    roll: 0  # rad
    pitch: 0  # rad
    yaw:
      initial: 0  # rad
      changes:
        - {time: 20, value: 1.5707963267948966, ramp: 10}
    force: 5  # N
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
  metrics:
    force_band: 0.05  # 1
    impact_window: 1  # s
    final_window: 1  # s
    oscillation_window: 5  # s
    altitude_band: 0.01  # m
# What each run loads: base.text, then base.overrides and the run's own values as --set.
base:
  origin: "scenarios/paper-force.yaml (built-in)"
  default_name: "paper-force"
  overrides:
    - "duration=0.1"
  text: |2
    # Paper, section 4.2 (Table 2, Fig. 6): hold 5 N against a 1000 N/m ceiling at 5 m, then
    # rotate in yaw while in contact (the light bulb). Force-error admittance filter, eq. (10)-(13).
    # Where the paper is silent: the yaw turn (a quarter turn, 20 s to 30 s, after the paper's
    # force settles at 18 s); the duration (60 s: with the paper's gains this model's force enters
    # the 5 % band only at ~50 s, see README "The paper's studies"); the filter acts from first contact.
    name: paper-force
    description: "Table 2 / Fig. 6: 5 N on a 1000 N/m ceiling through Q(s) = 1/(s^2+400s+1), then a yaw turn"
    duration: 60.0        # s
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
        normal: [0.0, 0.0, -1.0]  # a ceiling (paper)
        distance: 5.0      # m: its height z_e (paper)
        stiffness: 1000.0  # N/m (paper: k_e)
        damping: 0.0       # N s/m (a pure spring, as eq. 11)
    controller:
      derivative: error    # eq. (5)-(6) read literally: the 10 s reference step kicks
      altitude: {kp: 30.0, ki: 0.1, kd: 30.0}
      roll: {kp: 10.0, ki: 0.0, kd: 4.0}
      pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
      yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
    force_control:
      mode: force_error    # eq. (10)-(13): z_c = Q(s) (f_d - f_e), z'_d = z_d + z_c
      filter: {a: 1.0, b: 400.0, k: 1.0}
      engage:
        mode: on_contact   # the paper is silent; the filter acts once a force is measured
        threshold: 0.0     # N: any compressive force
    references:
      z:
        initial: 4.98      # m
        changes:
          - {time: 10.0, value: 5.0}   # s, m
      force: 5.0           # N (paper: f_d)
      yaw:
        initial: 0.0       # rad
        changes:
          - {time: 20.0, value: 1.5707963267948966, ramp: 10.0}   # a quarter turn over 10 s
    initial:
      position: [0.0, 0.0, 0.0]   # m: on the ground, at rest, level
