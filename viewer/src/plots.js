// The force and altitude plots beside the 3D view (uPlot), each with a vertical cursor at the
// replay time. Dragging across a plot zooms its time axis (a double click zooms back out); a
// click without a drag moves the replay to the time clicked.
import uPlot from 'uplot';

const FORCE = {
  id: 'force', title: 'Contact force (N)',
  series: [['f_contact', 'f_contact', '#e06000', []], ['f_desired', 'f_desired', '#555555', [6, 4]]],
};
const ALTITUDE = {
  id: 'altitude', title: 'Altitude (m)',
  series: [['z', 'z', '#1f77d0', []], ['z_ref', 'z_ref', '#555555', [6, 4]]],
};

class Plot {
  constructor(parent, spec, run, onSeek) {
    const p = run.plots.values;
    this.container = document.createElement('div');
    this.container.className = 'qf-plot';
    this.container.id = `qf-plot-${spec.id}`;
    parent.appendChild(this.container);
    const data = [p.t, ...spec.series.map(([column]) => p[column])];
    const options = {
      title: spec.title,
      width: 400,
      height: 200,
      scales: { x: { time: false } },
      axes: [{ label: 't (s)' }, {}],
      series: [{ label: 't (s)', value: (u, v) => (v == null ? '' : v.toFixed(3)) },
        ...spec.series.map(([, label, stroke, dash]) => ({
          label, stroke, dash, width: 1.5, points: { show: false },
          value: (u, v) => (v == null ? '' : v.toFixed(4)),
        }))],
      legend: { live: true },
      // After every redraw (a resize, a zoom) the cursor line moves to the replay time again.
      hooks: { draw: [() => this.placeCursor()] },
    };
    this.u = new uPlot(options, data, this.container);
    this.cursor = document.createElement('div');
    this.cursor.className = 'qf-cursor';
    this.u.over.appendChild(this.cursor);
    let down = null;
    this.u.over.addEventListener('mousedown', (e) => { down = [e.clientX, e.clientY]; });
    this.u.over.addEventListener('mouseup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 3) {
        onSeek(this.u.posToVal(e.offsetX, 'x'));
      }
      down = null;
    });
    this.time_s = 0;
  }

  /// The height (CSS px) of what surrounds the canvas: the title and the legend.
  chromeHeight() {
    const height = (selector) => this.u.root.querySelector(selector).offsetHeight;
    return height('.u-title') + height('.u-legend');
  }

  resize(width, height) {
    this.u.setSize({ width, height });
  }

  setTime(time_s) {
    this.time_s = time_s;
    this.placeCursor();
  }

  placeCursor() {
    if (!this.cursor) return;  // the first draw, inside the constructor
    const x = this.u.valToPos(this.time_s, 'x');
    const inside = x >= 0 && x <= this.u.bbox.width / uPlot.pxRatio;
    this.cursor.style.display = inside ? 'block' : 'none';
    this.cursor.style.left = `${x}px`;
  }

  /// The time under the cursor line, read back from its pixel position (for the page's tests).
  cursorTime() {
    return this.cursor.style.display === 'none' ? null
      : this.u.posToVal(parseFloat(this.cursor.style.left), 'x');
  }
}

export function makePlots(parent, run, onSeek) {
  return [new Plot(parent, FORCE, run, onSeek), new Plot(parent, ALTITUDE, run, onSeek)];
}
