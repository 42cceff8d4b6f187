# Beyond the paper: the paper's task between a take-off and a landing. The vehicle rests on a
# ground plane (it starts at its rest depth), climbs to the ceiling and holds 5 N through the
# paper's force-error loop as paper-force does, lets go, and comes down to rest on the ground
# with its rotors at their minimum thrust (0 N: it is commanded below the ground).
name: take-off-and-land
description: "From rest on the ground to 5 N on the 1000 N/m ceiling at 5 m (the paper's loop), and back to rest on the ground"
duration: 75.0        # s
physics_dt: 0.001     # s
control_dt: 0.001     # s
output:
  dt: 0.001           # s
vehicle:
  mass: 1.0                       # kg (paper)
  arm_length: 0.25                # m (paper)
  inertia: [0.0128, 0.0128, 0.0232]   # kg m^2 (as paper-force)
  yaw_moment_coefficient: 0.0383  # m (as paper-force)
  rotor:
    thrust_min: 0.0   # N: rotors push, never pull; landed, they stop
environment:
  surface:
    normal: [0.0, 0.0, -1.0]  # the paper's ceiling
    distance: 5.0      # m
    stiffness: 1000.0  # N/m
    damping: 0.0       # N s/m
  planes:
    - normal: [0.0, 0.0, 1.0]   # the ground, z = 0
      distance: 0.0    # m
      stiffness: 10000.0   # N/m: at rest m g / k = 0.98 mm deep
      damping: 200.0   # N s/m: critical for 1 kg on 10000 N/m
      friction: {static: 0.8, kinetic: 0.6}   # it does not slide once down
      touches: centre  # no landing gear: the ground pushes at the centre of gravity
controller:
  derivative: error    # the paper's eq. (5)-(6)
  altitude: {kp: 30.0, ki: 0.1, kd: 30.0}   # Table 2
  roll: {kp: 10.0, ki: 0.0, kd: 4.0}
  pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
  yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
force_control:
  mode: force_error    # eq. (10)-(13), as paper-force
  filter: {a: 1.0, b: 400.0, k: 1.0}
  engage:
    mode: on_contact
    threshold: 0.0     # N
references:
  z:
    initial: 4.98      # m: the climb, as paper-force's
    changes:
      - {time: 10.0, value: 5.0}    # s, m: into contact
      - {time: 60.0, value: -0.5}   # s, m: down, below the ground (the rotors go to 0 N)
  force:
    initial: 5.0       # N
    changes:
      - {time: 60.0, value: 0.0}    # s, N: let go, once the force has settled (~50 s, as paper-force)
initial:
  position: [0.0, 0.0, -0.000981]   # m: at rest on the ground, m g / k deep
