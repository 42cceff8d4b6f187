// The page of `quadforce view`: a 3D replay of a run (scene.js) beside its force and altitude
// plots (plots.js), with play, pause, speed and a time slider. The run's data is in the page
// (run_data.js); nothing is fetched. The URL's fragment may name a start time and speed:
// view.html#t=12.5&speed=0.25.
//
// window.quadforceViewer is the page's interface for scripts and tests: time_s(), setTime(t),
// play(), pause(), playing(), sample() (the replay sample shown, from the run's data),
// vehicle() (the vehicle's pose read from the scene graph), objectNames(), cursorTimes().
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import 'uplot/dist/uPlot.min.css';
import './style.css';
import { readRun, sampleAt } from './run_data.js';
import { RunScene } from './scene.js';
import { makePlots } from './plots.js';

const SPEEDS = [0.05, 0.1, 0.25, 0.5, 1, 2, 5, 10];

function element(tag, attributes = {}, parent = null) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) {
    if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  if (parent) parent.appendChild(e);
  return e;
}

function fragmentOptions() {
  const options = {};
  for (const part of window.location.hash.replace(/^#/, '').split('&')) {
    const [key, value] = part.split('=');
    if (key && value !== undefined && Number.isFinite(Number(value))) options[key] = Number(value);
  }
  return options;
}

function layout(run) {
  const root = element('div', { id: 'qf-root' }, document.body);
  const header = element('header', { id: 'qf-header' }, root);
  element('h1', { text: `quadforce · ${run.scenario}` }, header);
  element('span', { id: 'qf-about', text: run.about }, header);
  const view = element('div', { id: 'qf-view' }, root);
  const side = element('aside', { id: 'qf-side' }, root);
  const readout = element('table', { id: 'qf-readout' }, side);
  const plots = element('div', { id: 'qf-plots' }, side);
  const bar = element('footer', { id: 'qf-controls' }, root);
  const play = element('button', { id: 'qf-play', type: 'button', title: 'Play or pause (space)' }, bar);
  const speed = element('select', { id: 'qf-speed', title: 'Replay speed' }, bar);
  for (const s of SPEEDS) element('option', { value: String(s), text: `${s}×` }, speed);
  speed.value = '1';
  const slider = element('input', {
    id: 'qf-time', type: 'range', min: '0', max: String(run.duration_s), step: 'any', value: '0',
    title: 'Replay time (s)',
  }, bar);
  const clock = element('output', { id: 'qf-clock' }, bar);
  const follow = element('label', { id: 'qf-follow-label', title: 'Keep the vehicle in view' }, bar);
  const followBox = element('input', { id: 'qf-follow', type: 'checkbox' }, follow);
  followBox.checked = true;
  follow.append(' follow');
  return { view, readout, plots, play, speed, slider, clock, followBox };
}

const READOUT = [
  ['z', 'z (m)', 4], ['z_ref', 'z_ref (m)', 4], ['f_contact', 'f_contact (N)', 3],
  ['f_desired', 'f_desired (N)', 3], ['yaw', 'yaw (rad)', 4], ['roll', 'roll (rad)', 5],
  ['pitch', 'pitch (rad)', 5], ['F_F', 'F_F (N)', 3], ['F_B', 'F_B (N)', 3],
  ['F_R', 'F_R (N)', 3], ['F_L', 'F_L (N)', 3],
];

function start() {
  const run = readRun(document);
  const ui = layout(run);
  const world = new RunScene(run);
  const v = run.replay.values;

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  ui.view.appendChild(renderer.domElement);
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
  camera.up.set(0, 0, 1);
  const l = run.vehicle.arm_length_m;
  const start_W = new THREE.Vector3(v.x[0], v.y[0], v.z[0]);
  // Behind, to the right and on the free side of the surface (below a ceiling), or above.
  const lift_W = run.surfaces.length > 0
    ? new THREE.Vector3().fromArray(run.surfaces[0].normal_W).multiplyScalar(3 * l)
    : new THREE.Vector3(0, 0, 4 * l);
  camera.position.copy(start_W).add(new THREE.Vector3(-6 * l, -9 * l, 0)).add(lift_W);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(start_W);
  controls.update();
  // Follow keeps the camera at the offset from the vehicle that the user last chose (orbiting,
  // panning, zooming), but not lower than 4 arm lengths above the ground plane z = 0, where the
  // runs start: near the ground it looks down on the vehicle.
  const followOffset = camera.position.clone().sub(controls.target);
  controls.addEventListener('end', () => followOffset.copy(camera.position).sub(controls.target));
  function follow() {
    controls.target.copy(world.vehicle.position);
    camera.position.copy(controls.target).add(followOffset);
    camera.position.z = Math.max(camera.position.z, Math.min(0, controls.target.z) + 4 * l);
    controls.update();
  }

  const readoutCells = READOUT.map(([, label]) => {
    const row = element('tr', {}, ui.readout);
    element('th', { text: label }, row);
    return element('td', {}, row);
  });

  let time_s = 0;
  let shown = -1;
  let playing = false;
  let lastFrame_ms = null;
  const plots = makePlots(ui.plots, run, (t) => setTime(t));

  function render() { renderer.render(world.scene, camera); }

  function setTime(t) {
    time_s = Math.min(Math.max(Number(t) || 0, 0), run.duration_s);
    const i = sampleAt(v.t, time_s);
    if (i !== shown) {
      world.show(i);
      if (ui.followBox.checked) follow();
      shown = i;
      READOUT.forEach(([column, , digits], k) => {
        readoutCells[k].textContent = v[column] ? v[column][i].toFixed(digits) : '';
      });
    }
    ui.slider.value = String(time_s);
    ui.clock.textContent = `t = ${time_s.toFixed(3)} s / ${run.duration_s.toFixed(3)} s`;
    for (const p of plots) p.setTime(time_s);
    render();
  }

  function setPlaying(on) {
    playing = on && time_s < run.duration_s;
    if (on && !playing) { setTime(0); playing = true; }  // play at the end starts over
    ui.play.textContent = playing ? '❚❚ pause' : '▶ play';
    lastFrame_ms = null;
  }

  function frame() {
    // Wall-clock time, not the frame's timestamp: when frames are slow (a software renderer),
    // the replay still runs at its speed, in fewer frames.
    const now_ms = performance.now();
    if (playing) {
      if (lastFrame_ms !== null) {
        const t = time_s + ((now_ms - lastFrame_ms) / 1000) * Number(ui.speed.value);
        setTime(t);
        if (time_s >= run.duration_s) setPlaying(false);
      }
      lastFrame_ms = now_ms;
    }
    requestAnimationFrame(frame);
  }

  function resize() {
    const w = Math.max(ui.view.clientWidth, 1);
    const h = Math.max(ui.view.clientHeight, 1);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    const plotWidth = Math.max(ui.plots.clientWidth, 200);
    // Each plot's canvas gets its share of the column less its title's and legend's height.
    const chrome_px = Math.max(...plots.map((p) => p.chromeHeight()));
    const plotHeight = Math.max(Math.floor(ui.plots.clientHeight / plots.length) - chrome_px - 6, 100);
    for (const p of plots) p.resize(plotWidth, plotHeight);
    render();
  }

  ui.play.addEventListener('click', () => setPlaying(!playing));
  ui.slider.addEventListener('input', () => setTime(ui.slider.value));
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target.tagName !== 'SELECT') {
      e.preventDefault();
      setPlaying(!playing);
    }
  });

  const options = fragmentOptions();
  if (options.speed !== undefined) {
    const nearest = SPEEDS.reduce((a, b) => (Math.abs(b - options.speed) < Math.abs(a - options.speed) ? b : a));
    ui.speed.value = String(nearest);
  }
  resize();
  // Once more after the first layout: the plots' titles and legends have their final height
  // only once the plots have their width.
  requestAnimationFrame(resize);
  setTime(options.t ?? 0);
  setPlaying(false);
  requestAnimationFrame(frame);

  const world_W = new THREE.Vector3();
  const attitude = new THREE.Quaternion();
  window.quadforceViewer = {
    run: { scenario: run.scenario, duration_s: run.duration_s, replay_rows: run.replay.rows,
           plot_rows: run.plots.rows,
           surfaces: run.surfaces.map((s) => ({ name: s.name, normal_W: s.normal_W,
                                                at_tool: s.at_tool })) },
    time_s: () => time_s,
    setTime,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    playing: () => playing,
    sample: () => ({
      index: shown, t: v.t[shown],
      position_W_m: [v.x[shown], v.y[shown], v.z[shown]],
      quaternion_WB_xyzw: [v.qx[shown], v.qy[shown], v.qz[shown], v.qw[shown]],
      rotor_thrust_N: [v.F_F[shown], v.F_B[shown], v.F_R[shown], v.F_L[shown]],
      f_contact_N: v.f_contact[shown],
    }),
    vehicle: () => ({
      position_W_m: world.vehicle.getWorldPosition(world_W).toArray(),
      quaternion_WB_xyzw: world.vehicle.getWorldQuaternion(attitude).toArray(),
      tool_W_m: world.tool.getWorldPosition(new THREE.Vector3()).toArray(),
      thrust_arrow_m: world.thrust.map((a) => (a.visible ? a.userData.length_m : 0)),
      // Per surface of run.surfaces, in order: its force arrow's length (m; 0 when hidden),
      // direction (unit, world frame) and where the arrow ends (the point the force acts at).
      contact_force_arrows_m: world.contactForces.map((a) => (a.visible ? a.userData.length_m : 0)),
      contact_force_directions_W: world.contactForces.map((a) => a.userData.direction_W ?? [0, 0, 0]),
      contact_force_points_W_m: world.contactForces.map((a) => a.userData.point_W_m ?? [0, 0, 0]),
      surface_names: run.surfaces.map((s) => s.name),
    }),
    objectNames: () => world.objectNames(),
    cursorTimes: () => plots.map((p) => p.cursorTime()),
    ready: true,
  };
}

try {
  start();
} catch (e) {
  const message = document.createElement('pre');
  message.id = 'qf-error';
  message.textContent = String(e && e.stack ? e.stack : e);
  document.body.appendChild(message);
  throw e;
}
