# quadforce scenario: every key resolved; SI units; see docs/scenario-format.md
name: paper-force
description: "Table 2 / Fig. 6: 5 N on a 1000 N/m ceiling through Q(s) = 1/(s^2+400s+1), then a yaw turn"
duration: 60  # s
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
