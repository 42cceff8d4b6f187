# Beyond the paper: press a vertical wall with 5 N through the geometric (SE(3)) controller. The
# vehicle hovers beside the wall at 1.5 m with a tool 0.3 m ahead of its centre of gravity, moves
# toward the wall until the tool touches, and the paper's force-error loop, acting along the
# wall's normal, brings the push to 5 N. The kind tracks the tool point: as the vehicle leans
# into the push, its centre of gravity rises (0.3 sin 0.47 = 0.14 m) and the tool stays put.
# Gravity acts along the wall: the tool is held by friction (mu_s = 0.6: it holds up to 3 N
# along the wall at 5 N), the thrust carries the weight and leans 0.47 rad toward the wall to
# push. A ground plane lies below.
name: wall-press
description: "Geometric controller: 5 N on a 1000 N/m vertical wall at x = 1 m, tool 0.3 m ahead, friction 0.6/0.5, ground below"
duration: 20.0        # s
physics_dt: 0.001     # s
control_dt: 0.001     # s
output:
  dt: 0.001           # s
vehicle:
  mass: 1.0                       # kg (the paper's vehicle)
  arm_length: 0.25                # m
  inertia: [0.0128, 0.0128, 0.0232]   # kg m^2 (as paper-force)
  yaw_moment_coefficient: 0.0383  # m (as paper-force)
  tool_offset: [0.3, 0.0, 0.0]    # m: ahead along body x, clear of the front rotor (0.25 m)
  rotor:
    thrust_min: 0.0   # N: rotors push, never pull
environment:
  surface:
    normal: [-1.0, 0.0, 0.0]  # a wall facing -x: the vehicle is on its -x side
    distance: 1.0      # m: the plane x = 1 m
    stiffness: 1000.0  # N/m
    damping: 5.0       # N s/m
    friction: {static: 0.6, kinetic: 0.5}
  planes:
    - normal: [0.0, 0.0, 1.0]   # the ground, z = 0
      distance: 0.0    # m
      stiffness: 10000.0   # N/m
      damping: 200.0   # N s/m
      friction: {static: 0.8, kinetic: 0.6}
      touches: centre
controller:
  kind: geometric
  params:             # the defaults (docs/controllers.md#geometric-controller-se3)
    k_x: 16.0         # N/m: m w^2, w = 4 rad/s
    k_v: 8.0          # N s/m: 2 zeta m w, zeta = 1
    k_r: 5.12         # N m/rad: J_xx w_R^2, w_R = 20 rad/s
    k_omega: 0.512    # N m s/rad: 2 J_xx w_R
    max_tilt: 0.6     # rad: the push leans 0.47 rad
force_control:
  mode: force_error    # the paper's eq. (10)-(13), along the wall's normal
  # Q(s) = 1 / (a s^2 + b s + k) with k = 0: an integral admittance. The geometric law has no
  # integral of its own, so the paper's k = 1 N/m would leave a force error (f = k_s f_d / (k +
  # k_s) with the loop's stiffness k_s = 15.8 N/m: 4.7 N); the force error settles with the time
  # constant b / k_s = 1.3 s.
  filter: {a: 1.0, b: 20.0, k: 0.0}
  engage:
    mode: on_contact
    threshold: 0.0     # N
references:            # of the tool point (the geometric kind tracks it)
  x:
    initial: 0.8       # m: the tool 0.2 m from the wall
    changes:
      - {time: 2.0, value: 1.02, ramp: 3.0}   # s, m, s: the tool to 2 cm beyond the wall
  y: 0.0               # m
  z: 1.5               # m: the tool's height
  force: 5.0           # N
initial:
  position: [0.5, 0.0, 1.5]   # m: the centre of gravity, hovering level beside the wall
