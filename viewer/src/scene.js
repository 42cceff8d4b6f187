// The 3D scene of a run in three.js, in the world frame of docs/conventions.md (z up; body x
// forward, y left, z up): the vehicle with its arms, four rotors and a thrust arrow per rotor
// along +z_B, the tool point, every surface (environment.surface and each plane), each one's
// force on the vehicle (friction included) as an arrow ending where it acts (the tool point, or
// the centre of gravity for a plane touched there), and the trajectory trace. Lengths in m; arrows scale with the run's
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
    this.addSurfaces();
    this.addVehicle(l);
    this.addTrace();
    // The regulated surface's force orange, the further planes' violet.
    this.contactForces = run.surfaces.map((s, k) => {
      const a = arrow(k === 0 && s.name === 'surface' ? 'contact_force' : `contact_force_${s.name}`,
                      s.name === 'surface' ? 0xf06a00 : 0x9a4dcc);
      a.visible = false;
      this.scene.add(a);
      return a;
    });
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

  addSurfaces() {
    const v = this.run.replay.values;
    this.start_W = new THREE.Vector3(v.x[0], v.y[0], v.z[0]);
    this.surfaces = this.run.surfaces.map((s) => {
      const d = s.drawing;
      const geometry = new THREE.BoxGeometry(d.size_m[0], d.size_m[1], d.size_m[2]);
      const panel = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({
        color: s.name === 'surface' ? 0xb8b49a : 0x9aa8b8, transparent: true, opacity: 0.45,
        depthWrite: false, side: THREE.DoubleSide,
      }));
      const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
                                           new THREE.LineBasicMaterial({ color: 0x6d6a55 }));
      panel.add(edges);
      panel.position.fromArray(d.centre_W_m);
      panel.quaternion.fromArray(d.quaternion_W_xyzw);
      panel.name = s.name;
      this.scene.add(panel);
      // The plane is unbounded; its drawn patch, centred on the start's foot, moves along the
      // plane with the vehicle.
      return { panel, normal_W: new THREE.Vector3().fromArray(s.normal_W),
               centre0_W: new THREE.Vector3().fromArray(d.centre_W_m) };
    });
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
    for (const s of this.surfaces) {
      const moved = this.vehicle.position.clone().sub(this.start_W);
      moved.addScaledVector(s.normal_W, -moved.dot(s.normal_W));
      s.panel.position.copy(s.centre0_W).add(moved);
    }
    const perN = this.run.thrust_arrow_m_per_N;
    ROTORS.forEach((id, k) => setArrowLength(this.thrust[k], perN * v[`F_${id}`][i],
                                             this.arrowWidth_m));
    this.flown.geometry.setDrawRange(0, i + 1);
    const tool_W = this.tool.getWorldPosition(new THREE.Vector3());
    this.run.surfaces.forEach((s, k) => {
      // The surface's force on the vehicle (normal and friction); the arrow ends where it acts.
      const a = this.contactForces[k];
      const f_W = new THREE.Vector3(v[`f${k}_x`][i], v[`f${k}_y`][i], v[`f${k}_z`][i]);
      const f_N = f_W.length();
      if (!(f_N > 0)) {
        a.visible = false;
        return;
      }
      const dir_W = f_W.divideScalar(f_N);
      const at_W = s.at_tool ? tool_W : this.vehicle.position;
      const length_m = this.run.force_arrow_m_per_N * f_N;
      a.position.copy(at_W).addScaledVector(dir_W, -length_m);
      a.setDirection(dir_W);
      a.userData.direction_W = dir_W.toArray();
      a.userData.point_W_m = at_W.toArray();
      setArrowLength(a, length_m, this.arrowWidth_m);
    });
  }

  /// The names of the scene's named objects, depth first.
  objectNames() {
    const names = [];
    this.scene.traverse((o) => { if (o.name) names.push(o.name); });
    return names;
  }
}
