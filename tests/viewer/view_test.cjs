// The viewer page in Debian's Chromium (headless, WebGL by SwiftShader), driven by
// playwright-core: run by view_test.sh.
//   node view_test.cjs CHROMIUM PAGE.html TRAJECTORY.csv OTHER_PAGE.html WALL_PAGE.html WALL.csv
//        SCREENSHOT.png
// PAGE.html is `quadforce view` of the run whose trajectory is TRAJECTORY.csv, WALL_PAGE.html
// that of a run with several surfaces and friction whose trajectory is WALL.csv. Checks:
//   - the page loads with no JavaScript error (uncaught or console.error) and asks for nothing
//     beyond its own file (it opens offline);
//   - the scene holds the vehicle, its four rotors and thrust arrows, the tool, the surface, the
//     contact force and the trace;
//   - moving the time slider (by value, and by a mouse click on it) shows the replay sample at or
//     just before that time, and the vehicle in the scene graph is at that sample's trajectory
//     position with its attitude (from roll, pitch, yaw), each rotor's arrow 0.05 m/N of its
//     thrust, the contact arrow there exactly when f_contact > 0; both plot cursors at that time;
//   - play advances the time, never faster than the chosen speed, and pause stops it;
//   - a screenshot whose 3D view and force plot are not blank (written to SCREENSHOT.png);
//   - OTHER_PAGE.html (another run) loads with no error either;
//   - WALL_PAGE.html draws every surface, and each one's force arrow at a sample is its force
//     on the vehicle from WALL.csv (f_contact along its normal plus its friction columns), in
//     length and direction, ending at the tool point or at the centre of gravity.
const fs = require('node:fs');
const { chromium } = require('playwright-core');
const { PNG } = require('pngjs');

const [executablePath, pagePath, csvPath, otherPath, wallPath, wallCsvPath, screenshotPath] =
  process.argv.slice(2);
const failures = [];
function check(ok, what) {
  if (!ok) failures.push(what);
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

function readCsv(path) {
  const [header, ...lines] = fs.readFileSync(path, 'utf8').trimEnd().split('\n');
  const names = header.split(',');
  const column = Object.fromEntries(names.map((n, i) => [n, i]));
  const rows = lines.map((l) => l.split(',').map(Number));
  return { column, rows, value: (row, name) => row[column[name]] };
}

/// q_WB of Z-Y-X Euler angles (roll about x, pitch about y, yaw about z), [x, y, z, w].
function quaternionZYX(roll, pitch, yaw) {
  const [cr, sr] = [Math.cos(roll / 2), Math.sin(roll / 2)];
  const [cp, sp] = [Math.cos(pitch / 2), Math.sin(pitch / 2)];
  const [cy, sy] = [Math.cos(yaw / 2), Math.sin(yaw / 2)];
  return [sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy];
}

function maxAbsDiff(a, b) { return Math.max(...a.map((v, i) => Math.abs(v - b[i]))); }

// Doubles on both sides: the page's replay channels are the trajectory's doubles (float64); the
// attitude goes through two quaternion formulas, equal to a few rounding errors.
const POSITION_TOL_M = 1e-12;
const QUATERNION_TOL = 1e-12;

async function openPage(browser, path, requests, errors) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 800 } });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console.error: ${m.text()}`);
    else if (m.type() === 'warning') console.log(`(console warning: ${m.text()})`);
  });
  page.on('request', (r) => requests.push(r.url()));
  const url = `file://${fs.realpathSync(path)}`;
  await page.goto(url);
  await page.waitForFunction(() => window.quadforceViewer && window.quadforceViewer.ready,
                             null, { timeout: 30000 });
  return { page, url };
}

async function checkSliderTime(page, tr, label) {
  const shown = await page.evaluate(() => {
    const v = window.quadforceViewer;
    return { slider: Number(document.getElementById('qf-time').value), time: v.time_s(),
             sample: v.sample(), vehicle: v.vehicle(), cursors: v.cursorTimes(),
             plotWidth_px: document.querySelector('.qf-plot .u-over').clientWidth,
             duration: v.run.duration_s };
  });
  const t = shown.slider;
  const sampleT = shown.sample.t;
  const row = tr.rows.find((r) => tr.value(r, 't') === sampleT);
  check(row !== undefined, `${label}: the sample shown (t = ${sampleT} s) is a trajectory sample`);
  if (!row) return;
  check(Math.abs(shown.time - t) < 1e-9, `${label}: the page's time ${shown.time} s is the slider's ${t} s`);
  // At or before the slider's time, by less than one replay period (1 / 250 Hz).
  check(sampleT <= t + 1e-9 && t - sampleT < 1 / 250 + 1e-9,
        `${label}: sample t = ${sampleT} s is the last one at or before the slider's ${t} s`);
  const p = ['x', 'y', 'z'].map((c) => tr.value(row, c));
  const dp = maxAbsDiff(shown.vehicle.position_W_m, p);
  check(dp <= POSITION_TOL_M,
        `${label}: vehicle at [${shown.vehicle.position_W_m.map((x) => x.toFixed(6))}] m in the scene, ` +
        `trajectory [${p.map((x) => x.toFixed(6))}] m (|diff| ${dp.toExponential(1)} m)`);
  const q = quaternionZYX(tr.value(row, 'roll'), tr.value(row, 'pitch'), tr.value(row, 'yaw'));
  const dq = Math.min(maxAbsDiff(shown.vehicle.quaternion_WB_xyzw, q),
                      maxAbsDiff(shown.vehicle.quaternion_WB_xyzw, q.map((x) => -x)));
  check(dq <= QUATERNION_TOL,
        `${label}: attitude q_WB [${shown.vehicle.quaternion_WB_xyzw.map((x) => x.toFixed(6))}] ` +
        `matches roll ${tr.value(row, 'roll').toFixed(5)}, pitch ${tr.value(row, 'pitch').toFixed(5)}, ` +
        `yaw ${tr.value(row, 'yaw').toFixed(5)} rad (|diff| ${dq.toExponential(1)})`);
  const thrust = ['F_F', 'F_B', 'F_R', 'F_L'].map((c) => 0.05 * tr.value(row, c));
  const dThrust = maxAbsDiff(shown.vehicle.thrust_arrow_m, thrust);
  check(dThrust <= 1e-12, `${label}: thrust arrows [${shown.vehicle.thrust_arrow_m.map((x) => x.toFixed(4))}] m ` +
        `= 0.05 m/N x rotor thrust`);
  const f = tr.value(row, 'f_contact');
  const arrow_m = shown.vehicle.contact_force_arrows_m[0];
  check(Math.abs(arrow_m - (f > 0 ? 0.05 * f : 0)) <= 1e-12,
        `${label}: contact force arrow ${arrow_m > 0 ? 'shown' : 'hidden'}, ` +
        `${arrow_m.toFixed(4)} m, for f_contact = ${f.toFixed(4)} N`);
  // The cursor lines sit on whole or fractional CSS pixels: one pixel of time.
  const pixel_s = shown.duration / shown.plotWidth_px;
  check(shown.cursors.every((c) => c !== null && Math.abs(c - t) <= pixel_s),
        `${label}: plot cursors at [${shown.cursors.map((c) => c && c.toFixed(3))}] s (within one pixel, ` +
        `${pixel_s.toFixed(3)} s, of ${t} s)`);
}

function screenshotChecks(png, box, label, predicate, minimum) {
  let count = 0;
  const colours = new Set();
  const s = 1;  // device pixel ratio 1 in this browser context
  for (let y = Math.floor(box.y * s); y < Math.floor((box.y + box.height) * s); ++y) {
    for (let x = Math.floor(box.x * s); x < Math.floor((box.x + box.width) * s); ++x) {
      const i = (y * png.width + x) * 4;
      const rgb = [png.data[i], png.data[i + 1], png.data[i + 2]];
      if (predicate(rgb)) ++count;
      colours.add((rgb[0] >> 3) << 10 | (rgb[1] >> 3) << 5 | (rgb[2] >> 3));
    }
  }
  check(count >= minimum, `${label}: ${count} pixels (at least ${minimum}); ${colours.size} distinct colours`);
  return colours.size;
}

(async () => {
  const tr = readCsv(csvPath);
  const browser = await chromium.launch({
    executablePath,
    // WebGL without a GPU: Chromium's software rasteriser, SwiftShader, through ANGLE.
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  try {
    const errors = [];
    const requests = [];
    const { page, url } = await openPage(browser, pagePath, requests, errors);

    const names = await page.evaluate(() => window.quadforceViewer.objectNames());
    for (const name of ['vehicle', 'rotor_F', 'rotor_B', 'rotor_R', 'rotor_L', 'thrust_F',
                        'thrust_B', 'thrust_R', 'thrust_L', 'tool', 'surface', 'contact_force',
                        'trace']) {
      check(names.includes(name), `the scene has ${name}`);
    }

    const slider = page.locator('#qf-time');
    // By value: in the tilted start, in contact, between two replay samples in the yaw turn, at
    // the end of the turn's ramp.
    for (const t of [0.1, 9, 22.0021, 25]) {
      await slider.fill(String(t));
      await checkSliderTime(page, tr, `slider set to ${t} s`);
    }
    // By the mouse: a click at 30 % and at 90 % of the slider's width.
    const box = await slider.boundingBox();
    for (const fraction of [0.3, 0.9]) {
      await page.mouse.click(box.x + fraction * box.width, box.y + box.height / 2);
      await checkSliderTime(page, tr, `slider clicked at ${fraction * 100} %`);
    }

    // Play at 2x until the replay has moved 0.3 s (frames may be slow: a software renderer on a
    // busy machine), then pause. It can never run ahead of 2x the wall time between the clicks.
    await slider.fill('1');
    await page.selectOption('#qf-speed', '2');
    const before = await page.evaluate(() => window.quadforceViewer.time_s());
    const started = Date.now();
    await page.click('#qf-play');
    await page.waitForFunction((t0) => window.quadforceViewer.time_s() > t0 + 0.3, before,
                               { timeout: 20000 });
    await page.click('#qf-play');
    const wall_s = (Date.now() - started) / 1000;
    const after = await page.evaluate(() => [window.quadforceViewer.time_s(),
                                             window.quadforceViewer.playing()]);
    await page.waitForTimeout(300);
    const later = await page.evaluate(() => window.quadforceViewer.time_s());
    const advanced = after[0] - before;
    check(advanced > 0.3 && advanced <= 2 * wall_s + 1e-6,
          `play at 2x: ${advanced.toFixed(3)} s of replay in ${wall_s.toFixed(2)} s of wall time`);
    check(!after[1] && later === after[0], 'pause stops the replay');

    // The picture: in contact, mid-turn.
    await slider.fill('23');
    await page.waitForTimeout(100);
    const png = PNG.sync.read(await page.screenshot({ path: screenshotPath }));
    const view = await page.locator('#qf-view').boundingBox();
    const background = [243, 244, 246];
    const colours = screenshotChecks(png, view, 'the 3D view draws beyond its background',
      (rgb) => maxAbsDiff(rgb, background) > 8, Math.round(0.02 * view.width * view.height));
    check(colours >= 64, `the 3D view has ${colours} distinct colours (at least 64)`);
    const forcePlot = await page.locator('#qf-plot-force canvas').boundingBox();
    // f_contact's stroke, #e06000.
    screenshotChecks(png, forcePlot, 'the force plot draws f_contact',
      (rgb) => maxAbsDiff(rgb, [0xe0, 0x60, 0x00]) < 40, 50);
    console.log(`screenshot: ${screenshotPath}`);

    const other = await openPage(browser, otherPath, requests, errors);
    const otherNames = await other.page.evaluate(() => window.quadforceViewer.objectNames());
    check(otherNames.includes('vehicle') && otherNames.includes('surface'),
          `${otherPath} loads, with the vehicle and the surface`);

    // Several surfaces and friction: each surface drawn, each force arrow the trajectory's.
    const wall = await openPage(browser, wallPath, requests, errors);
    const wallTr = readCsv(wallCsvPath);
    const wallNames = await wall.page.evaluate(() => window.quadforceViewer.objectNames());
    for (const name of ['surface', 'planes[0]', 'contact_force', 'contact_force_planes[0]']) {
      check(wallNames.includes(name), `${wallPath}: the scene has ${name}`);
    }
    let frictionSeen = false;
    for (const t of [0, 7]) {
      await wall.page.locator('#qf-time').fill(String(t));
      const shown = await wall.page.evaluate(() => {
        const v = window.quadforceViewer;
        return { sample: v.sample(), vehicle: v.vehicle(), surfaces: v.run.surfaces };
      });
      const row = wallTr.rows.find((r) => wallTr.value(r, 't') === shown.sample.t);
      check(row !== undefined, `${wallPath} at ${t} s: the sample shown is a trajectory sample`);
      if (!row) continue;
      shown.surfaces.forEach((s, k) => {
        const prefix = s.name === 'surface' ? '' : `plane${s.name.match(/\d+/)[0]}_`;
        const fn = wallTr.value(row, `${prefix}f_contact`);
        const ft = ['x', 'y', 'z'].map((c) => wallTr.value(row, `${prefix}f_t_${c}`));
        const f = s.normal_W.map((n, j) => fn * n + ft[j]);
        const norm = Math.hypot(...f);
        if (Math.hypot(...ft) > 1e-3) frictionSeen = true;
        const got = shown.vehicle.contact_force_arrows_m[k];
        let ok = Math.abs(got - 0.05 * norm) <= 1e-9;
        if (norm > 0) {
          const dir = shown.vehicle.contact_force_directions_W[k];
          const at = shown.vehicle.contact_force_points_W_m[k];
          const expectedAt = s.at_tool ? shown.vehicle.tool_W_m : shown.vehicle.position_W_m;
          ok = ok && maxAbsDiff(dir, f.map((x) => x / norm)) <= 1e-9 &&
               maxAbsDiff(at, expectedAt) <= 1e-9;
        }
        check(ok, `${wallPath} at ${t} s: ${s.name}'s arrow ${got.toFixed(4)} m for a force of ` +
              `[${f.map((x) => x.toFixed(3))}] N (friction [${ft.map((x) => x.toFixed(3))}] N) ` +
              `at the ${s.at_tool ? 'tool' : 'centre of gravity'}`);
      });
    }
    check(frictionSeen, `${wallPath}: a sample checked carries friction (|f_t| > 1 mN)`);

    const foreign = requests.filter((r) => r !== url && r !== other.url && r !== wall.url);
    check(foreign.length === 0, `the pages asked for nothing but themselves${
      foreign.length ? `: ${foreign.join(', ')}` : ''}`);
    check(errors.length === 0, `no JavaScript error${errors.length ? `: ${errors.join('; ')}` : ''}`);
  } finally {
    await browser.close();
  }
  if (failures.length) {
    console.error(`viewer_browser: FAIL: ${failures.length} check(s) failed`);
    process.exit(1);
  }
  console.log('viewer_browser: all checks passed');
})().catch((e) => {
  console.error(`viewer_browser: FAIL: ${e.stack || e}`);
  process.exit(1);
});
