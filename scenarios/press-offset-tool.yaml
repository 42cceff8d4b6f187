# Beyond the paper: the paper's 5 N press with the tool away from the centre of gravity, 5 cm
# ahead and 10 cm above it. The force at the tool then pitches the vehicle (0.25 N m at 5 N);
# the attitude loop holds that with a small tilt, whose thrust pushes the vehicle along the
# ceiling. Friction at the tool (mu = 0.5) and the horizontal position loop keep the tool where
# it touched. The vehicle takes off from a ground plane. No yaw turn: turning about the centre
# would swing the tool round a 5 cm circle (the light bulb turns about the tool; another issue).
# The attitude derivative acts on the measurement: on the error (eq. 5-6 as written) it
# differentiates the position loop's angles, which carry the pitch rate once friction pins the
# tool (v = -w x r), and the vehicle rings at 15 Hz in stick-slip (docs/controllers.md).
name: press-offset-tool
description: "The paper's 5 N press on the 1000 N/m ceiling with the tool at [0.05, 0, 0.1] m, friction mu 0.5, position hold, from a ground plane"
duration: 60.0        # s: the paper's loop settles at ~50 s (as paper-force)
physics_dt: 0.001     # s
control_dt: 0.001     # s
output:
  dt: 0.001           # s
vehicle:
  mass: 1.0                       # kg (paper)
  arm_length: 0.25                # m (paper)
  inertia: [0.0128, 0.0128, 0.0232]   # kg m^2 (as paper-force)
  yaw_moment_coefficient: 0.0383  # m (as paper-force)
  tool_offset: [0.05, 0.0, 0.1]   # m, body frame: ahead and above the centre of gravity
  rotor:
    thrust_min: 0.0   # N: rotors push, never pull
environment:
  surface:
    normal: [0.0, 0.0, -1.0]  # the paper's ceiling
    distance: 5.0      # m
    stiffness: 1000.0  # N/m
    damping: 0.0       # N s/m
    friction: {static: 0.5, kinetic: 0.5}   # at the tool
  planes:
    - normal: [0.0, 0.0, 1.0]   # the ground, z = 0
      distance: 0.0    # m
      stiffness: 10000.0   # N/m: at rest m g / k = 0.98 mm deep
      damping: 200.0   # N s/m: critical for 1 kg on 10000 N/m
      friction: {static: 0.8, kinetic: 0.6}
      touches: centre  # no landing gear: the ground pushes at the centre of gravity
controller:
  derivative: measurement   # e_dot = -y_dot: see above
  altitude: {kp: 30.0, ki: 0.1, kd: 30.0}   # Table 2
  roll: {kp: 10.0, ki: 0.0, kd: 4.0}
  pitch: {kp: 10.0, ki: 0.0, kd: 4.0}
  yaw: {kp: 20.0, ki: 0.0, kd: 4.0}
  horizontal: position   # hold x = y = 0 (references.x, .y)
force_control:
  mode: force_error    # eq. (10)-(13), as paper-force
  filter: {a: 1.0, b: 400.0, k: 1.0}
  engage:
    mode: on_contact
    threshold: 0.0     # N
references:
  z:
    initial: 4.88      # m: the centre of gravity 2 cm below the tool's contact height (as paper-force)
    changes:
      - {time: 10.0, value: 4.9}    # s, m: the tool at the ceiling
  force: 5.0           # N
initial:
  position: [0.0, 0.0, -0.000981]   # m: at rest on the ground, m g / k deep
