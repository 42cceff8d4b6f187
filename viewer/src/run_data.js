// The run a page shows: the JSON that `quadforce view` writes into the page's
// <script id="quadforce-run" type="application/json"> (src/quadforce/io/run_view.hpp documents
// every field). Signals arrive as base64 little-endian Float64 (the replay) or Float32 (the
// plots) arrays, one per channel; SI units, world frame z up (docs/conventions.md).

export const FORMAT = 'quadforce-view/2';

function decode(base64, ArrayType, rows, name) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
  const values = new ArrayType(bytes.buffer);
  if (values.length !== rows) {
    throw new Error(`quadforce view: channel ${name} has ${values.length} values, expected ${rows}`);
  }
  return values;
}

function channels(table, ArrayType) {
  const out = {};
  for (const [name, base64] of Object.entries(table.channels)) {
    out[name] = decode(base64, ArrayType, table.rows, name);
  }
  return out;
}

/// Reads and decodes the page's run; throws with what is wrong.
export function readRun(documentRef) {
  const element = documentRef.getElementById('quadforce-run');
  if (!element) throw new Error('quadforce view: the page holds no run (#quadforce-run)');
  const run = JSON.parse(element.textContent);
  if (run.format !== FORMAT) {
    throw new Error(`quadforce view: expected run format ${FORMAT}, found ${run.format}`);
  }
  run.replay.values = channels(run.replay, Float64Array);
  run.plots.values = channels(run.plots, Float32Array);
  return run;
}

/// The index of the last of the increasing times `t` at or before `time_s` (0 before the first).
export function sampleAt(t, time_s) {
  let lo = 0;
  let hi = t.length - 1;
  if (!(time_s > t[0])) return 0;
  if (time_s >= t[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= time_s) lo = mid;
    else hi = mid;
  }
  return lo;
}
