// The 3D scene of a run in three.js, in the world frame of docs/conventions.md (z up; body x
// forward, y left, z up): the vehicle with its arms, four rotors and a thrust arrow per rotor
// along +z_B, the tool point, the surface, the contact force on the vehicle as an arrow ending at
// the tool point, and the trajectory trace. Lengths in m; arrows scale with the run's
// thrust_arrow_m_per_N and force_arrow_m_per_N.
import * as THREE from 'three';

const ROTORS = ['F', 'B', 'R', 'L'];  // eq. (2)'s order, as in the trajectory's F_F, F_B, F_R, F_L

function arrow(name, colour) {
  const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, colour);
  a.name = name;
  return a;
}

function setArrowLength(a, length_m, width_m) {
  a.visible = length_m > 1e-6;
  a.userData.length_m = a.visible ? length_m : 0;
  if (a.visible) a.setLength(length_m, Math.min(0.3 * length_m, 4 * width_m), 2 * width_m);
}

export class RunScene {
  constructor(run) {
    this.run = run;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf3f4f6);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.0));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(3, -4, 8);
    this.scene.add(sun);
    const under = new THREE.DirectionalLight(0xffffff, 0.8);  // a ceiling task is seen from below
    under.position.set(-3, 4, -8);
    this.scene.add(under);

    const l = run.vehicle.arm_length_m;
    this.arrowWidth_m = Math.max(0.006, 0.04 * l);
    this.addGround();
    this.addSurface();
    this.addVehicle(l);
    this.addTrace();
    this.contactForce = arrow('contact_force', 0xf06a00);
    this.scene.add(this.contactForce);
  }

  addGround() {
    const grid = new THREE.GridHelper(20, 40, 0x7a838d, 0xb8bec6);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; the ground is the world x-y plane
    grid.name = 'ground';
    this.scene.add(grid);
    this.grid = grid;
    const axes = new THREE.AxesHelper(0.5);  // world x red, y green, z blue
    axes.name = 'world_axes';
    this.scene.add(axes);
  }

  addSurface() {
    const s = this.run.surface;
    if (!s) return;
    const d = s.drawing;
    const geometry = new THREE.BoxGeometry(d.size_m[0], d.size_m[1], d.size_m[2]);
    const panel = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
      color: 0xb8b49a, transparent: true, opacity: 0.45, depthWrite: false, side: THREE.DoubleSide,
    }));
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
                                         new THREE.LineBasicMaterial({ color: 0x6d6a55 }));
    panel.add(edges);
    panel.position.fromArray(d.centre_W_m);
    panel.quaternion.fromArray(d.quaternion_W_xyzw);
    panel.name = 'surface';
    this.scene.add(panel);
    this.surface = panel;
    this.surfaceNormal_W = new THREE.Vector3().fromArray(s.normal_W);
    // The plane is unbounded; its drawn patch, centred on the start's foot, moves along the
    // plane with the vehicle.
    this.surfaceCentre0_W = new THREE.Vector3().fromArray(d.centre_W_m);
    const v = this.run.replay.values;
    this.start_W = new THREE.Vector3(v.x[0], v.y[0], v.z[0]);
  }

  addVehicle(l) {
    const vehicle = new THREE.Group();
    vehicle.name = 'vehicle';
    const body = new THREE.MeshStandardMaterial({ color: 0x30343c, roughness: 0.6 });
    const armWidth = Math.max(0.01, 0.08 * l);
    vehicle.add(new THREE.Mesh(new THREE.BoxGeometry(2 * l, armWidth, armWidth), body));
    vehicle.add(new THREE.Mesh(new THREE.BoxGeometry(armWidth, 2 * l, armWidth), body));
    vehicle.add(new THREE.Mesh(new THREE.BoxGeometry(0.3 * l, 0.3 * l, 0.16 * l), body));
    // The run gives them (F, B, R, L): Front +x, Back -x, Right -y, Left +y.
    this.rotorPositions_B = this.run.vehicle.rotor_positions_B_m.map((p) => new THREE.Vector3(...p));
    this.thrust = [];
    ROTORS.forEach((id, i) => {
      // The front rotor red, the others grey: the heading (yaw) is visible.
      const disc = new THREE.Mesh(
        new THREE.CylinderGeometry(0.4 * l, 0.4 * l, 0.02 * l, 40),
        new THREE.MeshStandardMaterial({
          color: i === 0 ? 0xd93030 : 0x9098a0, transparent: true, opacity: 0.75,
        }));
      disc.rotation.x = Math.PI / 2;  // a cylinder's axis is its y; a rotor's is z_B
      disc.position.copy(this.rotorPositions_B[i]);
      disc.position.z = armWidth / 2;
      disc.name = `rotor_${id}`;
      vehicle.add(disc);
      const a = arrow(`thrust_${id}`, 0x1f77d0);
      a.position.copy(this.rotorPositions_B[i]);
      vehicle.add(a);
      this.thrust.push(a);
    });
    const toolOffset_B = new THREE.Vector3().fromArray(this.run.vehicle.tool_offset_B_m);
    const tool = new THREE.Mesh(new THREE.SphereGeometry(Math.max(0.008, 0.05 * l), 20, 12),
                                new THREE.MeshStandardMaterial({ color: 0xf0b000 }));
    tool.position.copy(toolOffset_B);
    tool.name = 'tool';
    vehicle.add(tool);
    if (toolOffset_B.length() > 1e-9) {
      const stem = new THREE.Line(
        new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), toolOffset_B]),
        new THREE.LineBasicMaterial({ color: 0xf0b000 }));
      stem.name = 'tool_stem';
      vehicle.add(stem);
    }
    this.tool = tool;
    this.vehicle = vehicle;
    this.scene.add(vehicle);
  }

  addTrace() {
    const v = this.run.replay.values;
    const n = v.t.length;
    const points = new Float32Array(3 * n);
    for (let i = 0; i < n; ++i) {
      points[3 * i] = v.x[i];
      points[3 * i + 1] = v.y[i];
      points[3 * i + 2] = v.z[i];
    }
    const whole = new THREE.BufferGeometry();
    whole.setAttribute('position', new THREE.BufferAttribute(points, 3));
    const trace = new THREE.Line(whole, new THREE.LineBasicMaterial({ color: 0xa0a8b0 }));
    trace.name = 'trace';
    this.scene.add(trace);
    // The part flown up to the replay time, over the whole trace.
    const flown = new THREE.BufferGeometry();
    flown.setAttribute('position', new THREE.BufferAttribute(points, 3));
    this.flown = new THREE.Line(flown, new THREE.LineBasicMaterial({ color: 0x1f77d0 }));
    this.flown.name = 'trace_flown';
    this.scene.add(this.flown);
  }

  /// Places everything at replay sample `i`.
  show(i) {
    const v = this.run.replay.values;
    this.vehicle.position.set(v.x[i], v.y[i], v.z[i]);
    this.vehicle.quaternion.set(v.qx[i], v.qy[i], v.qz[i], v.qw[i]);
    this.vehicle.updateMatrixWorld(true);
    // The ground grid (1 m snaps of its 0.5 m spacing: it looks fixed) and the surface's patch
    // follow the vehicle.
    this.grid.position.set(Math.round(v.x[i]), Math.round(v.y[i]), 0);
    if (this.surface) {
      const moved = this.vehicle.position.clone().sub(this.start_W);
      moved.addScaledVector(this.surfaceNormal_W, -moved.dot(this.surfaceNormal_W));
      this.surface.position.copy(this.surfaceCentre0_W).add(moved);
    }
    const perN = this.run.thrust_arrow_m_per_N;
    ROTORS.forEach((id, k) => setArrowLength(this.thrust[k], perN * v[`F_${id}`][i],
                                             this.arrowWidth_m));
    this.flown.geometry.setDrawRange(0, i + 1);
    const f_N = v.f_contact[i];
    if (this.surfaceNormal_W && f_N > 0) {
      // The force on the vehicle acts along the surface normal; the arrow ends at the tool point.
      const length_m = this.run.force_arrow_m_per_N * f_N;
      const tool_W = this.tool.getWorldPosition(new THREE.Vector3());
      this.contactForce.position.copy(tool_W).addScaledVector(this.surfaceNormal_W, -length_m);
      this.contactForce.setDirection(this.surfaceNormal_W);
      setArrowLength(this.contactForce, length_m, this.arrowWidth_m);
    } else {
      this.contactForce.visible = false;
    }
  }

  /// The names of the scene's named objects, depth first.
  objectNames() {
    const names = [];
    this.scene.traverse((o) => { if (o.name) names.push(o.name); });
    return names;
  }
}
