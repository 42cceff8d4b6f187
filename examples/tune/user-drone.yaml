# The user drone of issue 16, for `quadforce tune`'s worked example (docs/tuning.md): a 1.6 kg
# quadrotor holding 8 N against a 300 N/m ceiling at 5 m, with rotors of 0 to 8 N each and a
# 30 ms lag, flown by the paper's controller (paper-force's gains and force-error filter, the
# values that tune starts from). Assumed where the user gave nothing:
# - the paper's geometry (0.25 m arms, the same yaw moment coefficient), and its inertia scaled
#   with the mass (the same shape, 1.6 times heavier): 1.6 x [0.0128, 0.0128, 0.0232] kg m^2;
# - paper-force's approach (4.98 m, then 5 m at 10 s) and its quarter-turn yaw ramp in contact
#   (20 s to 30 s), so that the tuned filter is judged through the turn too;
# - 40 s in all: 10 s after the turn for "settled" (in the band to the end) to mean something.
name: user-drone
description: "Issue 16's user drone: 1.6 kg, 8 N on a 300 N/m ceiling, rotors 0..8 N, 30 ms lag"
duration: 40.0        # s
physics_dt: 0.001     # s
control_dt: 0.001     # s
output:
  dt: 0.001           # s
vehicle:
  mass: 1.6                       # kg (user)
  arm_length: 0.25                # m (assumed: the paper's)
  inertia: [0.02048, 0.02048, 0.03712]   # kg m^2 (assumed: the paper's scaled by 1.6)
  yaw_moment_coefficient: 0.0383  # m (assumed: the paper's)
  rotor:
    thrust_min: 0.0      # N (user: the rotors cannot push down)
    thrust_max: 8.0      # N (user)
    time_constant: 0.03  # s (user: 30 ms lag)
environment:
  surface:
    normal: [0.0, 0.0, -1.0]  # a ceiling
    distance: 5.0      # m: its height z_e
    stiffness: 300.0   # N/m (user: k_e)
    damping: 0.0       # N s/m (a pure spring)
controller:
  derivative: error    # as paper-force
  altitude: {kp: 30.0, ki: 0.1, kd: 30.0}
  roll: {kp: 10.0, ki: 0.0, kd: 4.0}
  pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
  yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
force_control:
  mode: force_error    # the paper's eq. (10)-(13): z_c = Q(s) (f_d - f_e), Q = k/(s^2 + b s + a)
  filter: {a: 1.0, b: 400.0, k: 1.0}   # the paper's, tune's starting point
  engage:
    mode: on_contact
    threshold: 0.0     # N
references:
  z:
    initial: 4.98      # m
    changes:
      - {time: 10.0, value: 5.0}   # s, m
  force: 8.0           # N (user: f_d)
  yaw:
    initial: 0.0       # rad
    changes:
      - {time: 20.0, value: 1.5707963267948966, ramp: 10.0}   # a quarter turn over 10 s
initial:
  position: [0.0, 0.0, 0.0]   # m: on the ground, at rest, level
