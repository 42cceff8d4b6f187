# paper-force with one reading changed: the ceiling is a damped spring. Of the readings the
# paper leaves open (docs/reproduction.md), this one comes closest to its three facts: the
# damping is fitted by `make reproduce` so that the impact peak is the paper's 37 N. It does
# not change the settling time (still ~50 s, not 18 s). paper-force stays the literal reading.
# Where the paper is silent: the yaw turn (a quarter turn, 20 s to 30 s, after the paper's
# force settles at 18 s); the duration (60 s: with the paper's gains this model's force enters
# the 5 % band only at ~50 s, see README "The paper's studies"); the filter acts from first contact.
name: paper-force-damped
description: "paper-force on a damped ceiling (76.3672 N s/m): the reading closest to the paper's 37 N impact"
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
    distance: 5.0        # m (paper)
    stiffness: 1000.0  # N/m (paper: k_e)
    damping: 76.3672   # N s/m: fitted by scripts/reproduce.py to the paper's 37 N impact peak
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
