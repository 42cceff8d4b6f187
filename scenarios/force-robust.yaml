# Beyond the paper: 5 N on a ceiling whose height and stiffness are only roughly known, with the
# hybrid force-control mode (docs/controllers.md): a guarded climb toward the expected ceiling,
# then a ramped force reference fed forward on the thrust, contact damping and an altitude
# reference from an online stiffness estimate; then the paper's quarter turn in yaw.
# The paper's vehicle, gains and task (f_d = 5 N, a 1000 N/m ceiling nominally at 5 m). What the
# controller expects is stated below (force_control.assumed_ceiling); the true surface is
# environment.surface, which a sweep varies:
#   quadforce sweep force-robust --param environment.surface.stiffness=100:100000:7:log \
#     --param environment.surface.distance=4.95:5.05:5 --out runs/force-robust-map
name: force-robust
description: "Hybrid force control: guarded approach to a ceiling within 5 cm of 5 m, 5 N by feed-forward with stiffness estimation, then a yaw turn"
duration: 40.0        # s
physics_dt: 0.001     # s
control_dt: 0.001     # s
output:
  dt: 0.001           # s
vehicle:
  mass: 1.0                       # kg (paper)
  arm_length: 0.25                # m (paper)
  inertia: [0.0128, 0.0128, 0.0232]   # kg m^2 (as paper-force)
  yaw_moment_coefficient: 0.0383  # m (as paper-force)
environment:
  surface:
    normal: [0.0, 0.0, -1.0]  # a ceiling
    distance: 5.0      # m: the true height (a sweep varies it)
    stiffness: 1000.0  # N/m: the true k_e (a sweep varies it)
    damping: 0.0       # N s/m
controller:
  derivative: error    # the paper's form; its lead (kd/kp = 1 s) is part of the residual loop's time constant
  altitude: {kp: 30.0, ki: 0.1, kd: 30.0}   # Table 2
  roll: {kp: 10.0, ki: 0.0, kd: 4.0}
  pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
  yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
force_control:
  mode: hybrid
  engage:
    mode: on_contact
    threshold: 0.0     # N: any compressive force
  assumed_ceiling:
    height: 5.0        # m: expected; the true height is within +-5 cm
    stiffness: 1000.0  # N/m: the estimator's first guess
  hybrid:
    search_range: 0.08       # m: the +-5 cm the height is known to, plus 3 cm in which the
                             # climb has slowed to contact_speed (the altitude loop lags its
                             # reference by ~1 s)
    approach_speed: 0.5      # m/s
    contact_speed: 0.02      # m/s: the impact speed
    braking_distance: 0.5    # m
    force_ramp: 0.3          # s
    residual_time_constant: 1.5   # s: at least kd/kp = 1 s with the derivative on the error
    estimation_window: 0.05  # s
    damping_ratio: 2.0       # sampled at 1 kHz, the 50 Hz contact mode of a 1e5 N/m ceiling
                             # keeps less damping than it is given; 1.0 lets it bounce
    stiffness: online
references:
  z: 5.13             # m: the top of the search band, plus 5 cm; the climb stops there
  force: 5.0           # N
  yaw:
    initial: 0.0       # rad
    changes:
      - {time: 25.0, value: 1.5707963267948966, ramp: 10.0}   # a quarter turn over 10 s
initial:
  position: [0.0, 0.0, 0.0]   # m: on the ground, at rest, level
