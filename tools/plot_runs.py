#!/usr/bin/env python3
"""Figures of quadforce runs: the paper's Fig. 5 and Fig. 6 a-c.

    plot_runs.py RUN_DIR [RUN_DIR...] [--out DIR] [--label NAME]... [--figures NAMES]
                 [--format png,svg,pdf] [--no-title] [--width-in W] [--height-in H]
                 [--font-size PT]

Each RUN_DIR holds trajectory.csv (or trajectory.npy) and summary.json as written by
`quadforce run` (docs/outputs.md). Writes, in each --format (default PNG at 150 dpi and SVG),
into DIR (default: the run directory when there is one run; required with several runs):

    fig5_altitude        z, z_ref and z_cmd against t, the ceiling as a horizontal line; a
                         zoom panel on the first step of z_ref
    fig6a_force          f_contact and f_desired against t; a panel on the first second of
                         contact
    fig6b_altitude_zoom  z - z_e, z_ref - z_e, z_cmd - z_e in mm, near the ceiling
    fig6c_yaw            yaw and yaw_ref against t, the yaw error yaw - yaw_ref below

A figure that carries nothing for the runs (fig6a: no run has a force reference, or none
touches; fig6b: none comes near the ceiling; fig6c: no yaw motion) is skipped, with a line
on stdout saying why, unless --figures names it. Long runs are drawn decimated: per pixel
column the minimum and the maximum sample, so spikes stay.

First contact (summary.json contact_time_s) is a dashed vertical line, each jump of z_ref a
dotted one. Several runs are overlaid, one colour and marker per run, named by --label (in
order) or by the directory's base name.

The quadforce binary embeds this file and runs it as `PYTHON -c <this text> ARGS...`
(`quadforce plot`); it can also be run by itself with the same arguments. The output is
deterministic: the same runs give byte-identical PNG and SVG files. Errors go to stderr as
"quadforce: error: ...", with exit status 1 (2 for usage errors), and leave no figure behind.
"""

import argparse
import ast
import csv
import io
import json
import math
import os
import struct
import sys

if "PlotError" not in globals():
    # Run by itself from tools/: plot_common.py beside this file. (In the binary its text
    # comes first, cmake/embed_text.cmake -DPREFIX, and these names are already defined.)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from plot_common import GRID_STYLE, LABEL_STYLE, Parser, PlotError, import_plotting, \
        Team, publish, run_main, style_matplotlib

ADVICE = ("quadforce plot needs Python 3 with matplotlib: install Debian's python3-matplotlib "
          "(scripts/install-deps.sh does it), or set QUADFORCE_PYTHON")

# The trajectory columns the figures use (docs/outputs.md), and why.
COLUMNS = {
    "t": "time",
    "z": "Fig. 5 and 6b",
    "z_ref": "Fig. 5 and 6b, the reference steps",
    "z_cmd": "Fig. 5 and 6b",
    "f_contact": "Fig. 6a",
    "f_desired": "Fig. 6a",
    "yaw": "Fig. 6c",
    "yaw_ref": "Fig. 6c",
}
FIGURES = ("fig5_altitude", "fig6a_force", "fig6b_altitude_zoom", "fig6c_yaw")
FORMATS = ("png", "svg", "pdf")
DEFAULT_FORMATS = ("png", "svg")
# Whatever varies between invocations or machines, left out of each format's file.
METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None},
            "pdf": {"CreationDate": None, "Creator": None, "Producer": None}}
DPI = 150
DEFAULT_SIZE_IN = {"single": 6.4, "multi": 7.8, "one_row": 3.8, "two_rows": 5.4}
DEFAULT_FONT_PT = 10.0
NARROW_IN = 5.0  # a figure narrower than this (a paper's column) has its legend above the axes
# The largest magnitude of a trajectory value (any unit), as the C++ readers check it
# (io/run_files.hpp kMaxTrajectoryMagnitude).
MAX_MAGNITUDE = 1e15
ZOOM_BAND_M = 0.05  # Fig. 6b starts when z and z_ref are both this close to the ceiling.
CONTACT_ZOOM_S = 1.0  # Fig. 6a's second panel: the first second of contact,
CONTACT_LEAD_S = 0.05  # from a little before it (the force is zero up to contact).
# Yaw (and its reference) varying by less than this over a run is no yaw motion: nothing a
# figure in rad could show (the solver's round-off is some 1e-15 rad).
NO_YAW_MOTION_RAD = 1e-9
# An axis range set by the data is widened only so far: when the full range is more than
# this many times the range of the 1st..99th percentile (a run that diverges), the axis
# shows the percentile range and the figure says that the data leaves it.
ROBUST_RATIO = 20.0

# Single run: one colour per quantity. Several runs: one colour and marker per run, and the
# line style tells the quantity.
MEASURED, REFERENCE, COMMAND, ERROR = "#1f77b4", "#d62728", "#2ca02c", "#9467bd"
RUN_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
               "#17becf", "#bcbd22", "#7f7f7f")
RUN_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">")
STYLE = {
    "measured": {"linestyle": "-", "linewidth": 1.5},
    "reference": {"linestyle": "-.", "linewidth": 1.1},
    "command": {"linestyle": (0, (3, 1.5)), "linewidth": 1.3},
}
CONTACT_STYLE = {"linestyle": (0, (7, 3)), "linewidth": 0.9}
CEILING_STYLE = {"linestyle": "-", "linewidth": 2.5, "alpha": 0.45}
STEP_STYLE = {"linestyle": ":", "linewidth": 1.2}
CONTACT_GREY, STEP_GREY, CEILING_GREY = "0.1", "0.45", "0.4"
NOTE_STYLE, NOTE_RED = {"linestyle": "none", "marker": "$!$"}, "#b00000"  # a legend note
# Labels are plain text (z_ref, ψ − ψ_ref: the subscripts as in the trajectory's column
# names), not mathtext: parsing $z_{ref}$ and the like cost about a quarter of the drawing
# time (pyparsing, per label, font size and dpi). Only the note's marker above is mathtext,
# and it is drawn only for a diverging run.


def parse_args(argv):
    p = Parser(prog="quadforce plot",
               description="Figures of runs (the paper's Fig. 5 and Fig. 6 a-c) as PNG and SVG.")
    p.add_argument("run_dirs", nargs="+", metavar="RUN_DIR",
                   help="directory written by `quadforce run` (trajectory.csv or "
                        "trajectory.npy, summary.json)")
    p.add_argument("--out", metavar="DIR",
                   help="output directory (default: the run directory; required with several runs)")
    p.add_argument("--label", action="append", default=[], metavar="NAME",
                   help="legend name of the next run, in order (default: the directory's name)")
    p.add_argument("--figures", metavar="NAMES",
                   help="comma-separated figures to draw, by file stem (" + ", ".join(FIGURES) +
                        "); default: every one that carries information for the runs")
    p.add_argument("--format", metavar="FORMATS", default=",".join(DEFAULT_FORMATS),
                   help="comma-separated file formats, of " + ", ".join(FORMATS) +
                        " (default: %(default)s)")
    p.add_argument("--no-title", action="store_true",
                   help="no title on the figures (a paper's caption names them)")
    p.add_argument("--width-in", type=float, metavar="W",
                   help="figure width in inches (default: 6.4, 7.8 with several runs)")
    p.add_argument("--height-in", type=float, metavar="H",
                   help="figure height in inches (default: 3.8, 5.4 with two panels)")
    p.add_argument("--font-size", type=float, metavar="PT",
                   help="base font size in points, the others in proportion (default: 10)")
    # From `quadforce plot`: the staging directory it made inside the output directory; the
    # figures are written there and quadforce publishes them.
    p.add_argument("--stage", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if len(args.run_dirs) > 1 and not args.out:
        raise PlotError(f"{len(args.run_dirs)} runs to overlay need --out DIR: "
                        "where to write the figures")
    if len(args.label) > len(args.run_dirs):
        raise PlotError(f"--label given {len(args.label)} times for {len(args.run_dirs)} run(s)")
    args.figures = names_option("--figures", args.figures, FIGURES) if args.figures is not None \
        else None
    args.format = names_option("--format", args.format, FORMATS)
    for option, value in (("--width-in", args.width_in), ("--height-in", args.height_in),
                          ("--font-size", args.font_size)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise PlotError(f"{option}: expected a positive number, got {value:g}")
    return args


def names_option(option, text, allowed):
    """The comma-separated names of `text`, each one of `allowed`, in the order given."""
    names = [n.strip() for n in text.split(",")]
    if not text.strip() or any(not n for n in names):
        raise PlotError(f"{option}: expected comma-separated names of {', '.join(allowed)}, "
                        f"got '{text}'")
    for n in names:
        if n not in allowed:
            raise PlotError(f"{option}: unknown name '{n}' (expected one of {', '.join(allowed)})")
    return list(dict.fromkeys(names))


RUN_FILES = ("a run directory holds trajectory.csv or trajectory.npy, and summary.json, "
             "written by `quadforce run`")


def npy_header(path):
    """(field names, number of rows) of a .npy file holding a 1-D structured array, read from
    its header alone (https://numpy.org/doc/stable/reference/generated/numpy.lib.format.html),
    so that the file can be checked before numpy is imported."""
    def bad(what):
        return PlotError(f"{path}: {what} (expected the NumPy .npy file that "
                         "`quadforce run --trajectory npy` writes)")
    try:
        with open(path, "rb") as f:
            prefix = f.read(8)
            if len(prefix) < 8 or prefix[:6] != b"\x93NUMPY":
                raise bad("not a .npy file")
            major = prefix[6]
            if major not in (1, 2, 3):
                raise bad(f"unsupported .npy format version {major}.{prefix[7]}")
            size = 2 if major == 1 else 4
            length = f.read(size)
            if len(length) < size:
                raise bad("truncated header")
            (length,) = struct.unpack("<H" if major == 1 else "<I", length)
            text = f.read(length)
            if len(text) < length:
                raise bad("truncated header")
    except OSError as e:
        raise PlotError(f"{path}: cannot read: {e.strerror or e}") from None
    try:
        header = ast.literal_eval(text.decode("utf-8" if major == 3 else "latin1"))
    except (ValueError, SyntaxError, UnicodeDecodeError):
        raise bad("malformed header") from None
    if not isinstance(header, dict) or not {"descr", "fortran_order", "shape"} <= header.keys():
        raise bad("malformed header")
    descr, shape = header["descr"], header["shape"]
    if not isinstance(descr, list) or not all(isinstance(d, tuple) and len(d) >= 2
                                              and isinstance(d[0], str) for d in descr):
        raise bad("not a table of named columns")
    if not isinstance(shape, tuple) or len(shape) != 1 or not isinstance(shape[0], int):
        raise bad(f"shape {shape!r}, expected one dimension (one element per sample)")
    return [d[0] for d in descr], shape[0]


class Run:
    """One run directory: its files checked, its data loaded later."""

    def __init__(self, directory, label):
        self.directory = directory
        self.label = label
        self.trajectory = os.path.join(directory, "trajectory.csv")
        self.npy = False  # trajectory.npy rather than trajectory.csv
        self.summary_path = os.path.join(directory, "summary.json")
        self.header = []
        self.ceiling = 0.0
        self.duration = 0.0  # s, summary.json
        self.physics_dt = 0.0  # s, summary.json
        self.contact = None
        self.scenario = None
        self.data = {}
        self.steps = []  # times of the jumps of z_ref (reference_steps), once loaded

    def check(self):
        """Checks the files without numpy: the directory, the header, a first row, the summary."""
        if not os.path.exists(self.directory):
            raise PlotError(f"{self.directory}: no such run directory")
        if not os.path.isdir(self.directory):
            raise PlotError(f"{self.directory}: not a directory (expected a run directory "
                            "written by `quadforce run`)")
        npy = os.path.join(self.directory, "trajectory.npy")
        if os.path.isfile(npy):
            if os.path.isfile(self.trajectory):
                raise PlotError(f"{self.directory}: holds both trajectory.csv and trajectory.npy; "
                                "remove the one that does not belong to its summary.json")
            self.trajectory, self.npy = npy, True
            self.header, rows = npy_header(npy)
            self._check_columns()
            if rows == 0:
                raise PlotError(f"{self.trajectory}: no data rows (shape (0,))")
            self._read_summary()
            return
        if not os.path.isfile(self.trajectory):
            raise PlotError(f"{self.trajectory}: no such file ({RUN_FILES})")
        try:
            with open(self.trajectory, newline="", encoding="utf-8") as f:
                rows = csv.reader(f)
                self.header = [name.strip() for name in next(rows, [])]
                first = next(rows, None)
        except (OSError, UnicodeDecodeError, csv.Error) as e:
            raise PlotError(f"{self.trajectory}: cannot read: {e}") from None
        self._check_columns()
        if first is None or not any(field.strip() for field in first):
            raise PlotError(f"{self.trajectory}: no data rows, only the header")
        self._read_summary()

    def _check_columns(self):
        missing = [c for c in COLUMNS if c not in self.header]
        if missing:
            what = "column" if len(missing) == 1 else "columns"
            raise PlotError(f"{self.trajectory}: missing {what} " +
                            ", ".join(f"'{c}' ({COLUMNS[c]})" for c in missing))

    def _read_summary(self):
        try:
            with open(self.summary_path, encoding="utf-8") as f:
                summary = json.load(f)
        except FileNotFoundError:
            raise PlotError(f"{self.summary_path}: no such file ({RUN_FILES})") from None
        except (OSError, UnicodeDecodeError) as e:
            raise PlotError(f"{self.summary_path}: cannot read: {e}") from None
        except ValueError as e:
            raise PlotError(f"{self.summary_path}: not valid JSON: {e}") from None
        if not isinstance(summary, dict):
            raise PlotError(f"{self.summary_path}: expected a JSON object")

        def number(key, nullable=False):
            if key not in summary:
                raise PlotError(f"{self.summary_path}: missing key '{key}'")
            value = summary[key]
            if value is None and nullable:
                return None
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise PlotError(f"{self.summary_path}: '{key}': expected a number"
                                + (" or null" if nullable else "") + f", got {json.dumps(value)}")
            return float(value)

        # The plots draw the surface as the paper's ceiling, a horizontal line at z_e: its
        # distance from the origin (the height for the default normal [0, 0, -1]).
        self.ceiling = number("surface_distance_m")
        self.duration = number("duration_s")
        self.physics_dt = number("physics_dt_s")
        self.contact = number("contact_time_s", nullable=True)
        scenario = summary.get("scenario")
        self.scenario = scenario if isinstance(scenario, str) else None

    def load(self, np):
        """The columns of COLUMNS (self.data, also returned) from the trajectory."""
        if self.npy:
            self._load_npy(np)
            self._check_values(np)
            return self.data
        columns = [self.header.index(c) for c in COLUMNS]
        try:
            table = np.loadtxt(self.trajectory, delimiter=",", skiprows=1, usecols=columns,
                               ndmin=2, dtype=float)
        except (ValueError, IndexError) as e:
            raise PlotError(self._bad_row() or f"{self.trajectory}: cannot read the numbers: {e}") \
                from None
        if table.shape[0] == 0:
            raise PlotError(f"{self.trajectory}: no data rows, only the header")
        self.data = {name: np.ascontiguousarray(table[:, i]) for i, name in enumerate(COLUMNS)}
        self._check_values(np)
        return self.data

    def _check_values(self, np):
        """Refuses what no run writes, as the C++ readers do: a value that is not finite (nan,
        inf in any spelling) or beyond MAX_MAGNITUDE, times that do not increase from 0 s, and
        times after the run's end (its duration, plus half a physics step of rounding)."""
        for name in COLUMNS:
            bad = np.flatnonzero(~(np.abs(self.data[name]) <= MAX_MAGNITUDE))
            if bad.size:
                row = int(bad[0])
                raise PlotError(f"{self.trajectory}: row {row + 1}, column {name} is "
                                f"{self.data[name][row]!r}, expected a finite number of "
                                f"magnitude at most {MAX_MAGNITUDE:g}")
        t = self.data["t"]
        if t.size == 0:
            raise PlotError(f"{self.trajectory}: no data rows")
        back = np.flatnonzero(np.diff(t) <= 0)
        if t[0] < 0 or back.size:
            row = 0 if t[0] < 0 else int(back[0]) + 1
            raise PlotError(f"{self.trajectory}: row {row + 1}: expected t >= 0 s and "
                            f"increasing, found {t[row]!r}")
        if t[-1] > self.duration + 0.5 * self.physics_dt:
            raise PlotError(f"{self.trajectory}: row {t.size}: t = {t[-1]!r} s is after the end "
                            f"of the run (duration {self.duration!r} s, summary.json)")

    def _load_npy(self, np):
        """The columns of trajectory.npy as float64 arrays, the same doubles as the CSV's."""
        try:
            table = np.load(self.trajectory, allow_pickle=False)
            data = {name: np.ascontiguousarray(table[name], dtype=float) for name in COLUMNS}
        except (OSError, ValueError, TypeError, KeyError) as e:
            raise PlotError(f"{self.trajectory}: cannot read the numbers: {e}") from None
        if any(a.ndim != 1 for a in data.values()):
            raise PlotError(f"{self.trajectory}: expected one number per sample in each column")
        self.data = data

    def _bad_row(self):
        """The first row numpy could not read, as FILE:LINE: what (None if none is found)."""
        with open(self.trajectory, newline="", encoding="utf-8") as f:
            rows = csv.reader(f)
            next(rows, None)
            for line, row in enumerate(rows, start=2):
                if len(row) != len(self.header):
                    return (f"{self.trajectory}:{line}: {len(row)} fields, "
                            f"the header has {len(self.header)}")
                for name in COLUMNS:
                    text = row[self.header.index(name)]
                    try:
                        float(text)
                    except ValueError:
                        return (f"{self.trajectory}:{line}: column {name}: expected a number, "
                                f"got '{text}'")
        return None


def import_plotting_runs():
    """numpy and matplotlib (Agg), with the advice when this interpreter lacks them. Only what
    the figures use: matplotlib.figure.Figure, not pyplot (its import costs time)."""
    np, matplotlib, _ = import_plotting(ADVICE, pyplot=False)
    from matplotlib.figure import Figure as MplFigure
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D
    return np, matplotlib, MplFigure, Line2D, Legend


def style_runs(matplotlib, font_pt):
    """The style of the run figures; font_pt (None: the default 10 pt) sets every font size
    in the default's proportions."""
    scale = (font_pt or DEFAULT_FONT_PT) / DEFAULT_FONT_PT
    style_matplotlib(matplotlib, "quadforce-plot", LABEL_STYLE, GRID_STYLE, {
        "figure.figsize": (DEFAULT_SIZE_IN["single"], DEFAULT_SIZE_IN["one_row"]),
        "axes.titlesize": 11,
        "axes.xmargin": 0.0,
        "lines.markersize": 4.5,
        "pdf.fonttype": 42,  # TrueType in the PDF: text stays text, as in the SVG
    })
    if font_pt is not None:
        for key in ("font.size", "axes.labelsize", "xtick.labelsize", "ytick.labelsize",
                    "legend.fontsize", "axes.titlesize"):
            matplotlib.rcParams[key] = float(matplotlib.rcParams[key]) * scale


def reference_steps(np, t, z_ref):
    """Times where z_ref jumps: a sample-to-sample change that makes up at least half of the
    change within +-span/200 around it. A ramp, made of many small changes, gives none."""
    if len(t) < 2:
        return []
    d = np.abs(np.diff(z_ref))
    tiny = 1e-9 * max(1.0, float(np.max(np.abs(z_ref))))
    candidates = np.nonzero(d > tiny)[0]
    if candidates.size == 0:
        return []
    half_window = (t[-1] - t[0]) / 200.0
    total = np.concatenate(([0.0], np.cumsum(d)))  # total[k] = sum(d[:k])
    lo = np.searchsorted(t, t[candidates] - half_window, side="left")
    hi = np.searchsorted(t, t[candidates + 1] + half_window, side="right") - 1
    around = total[hi] - total[lo]
    jumps = candidates[d[candidates] >= 0.5 * around]
    return [float(t[i + 1]) for i in jumps]


def envelope(np, t, y, columns):
    """(t, y) reduced for drawing `columns` pixel columns wide: the samples split into that
    many runs of consecutive samples, each kept as its minimum and its maximum (in time
    order), with the first and last sample. A spike of one sample stays; lines look as drawn
    from every sample. Short series are returned as they are."""
    n = len(t)
    per = n // max(int(columns), 1)
    if per < 4:
        return t, y
    m = n // per  # full runs; the rest is kept whole
    blocks = y[:m * per].reshape(m, per)
    base = np.arange(m) * per
    keep = np.concatenate((base + np.argmin(blocks, axis=1), base + np.argmax(blocks, axis=1),
                           [0, n - 1], np.arange(m * per, n)))
    keep = np.unique(keep)  # sorted: time order
    return t[keep], y[keep]


def window(np, t, t0, t1):
    """The slice of samples with t0 <= t <= t1."""
    return slice(int(np.searchsorted(t, t0, side="left")),
                 int(np.searchsorted(t, t1, side="right")))


def padded(lo, hi, minimum_span):
    """[lo, hi] widened by 5 % on each side, and to at least minimum_span."""
    span = max(hi - lo, minimum_span)
    middle = (lo + hi) / 2
    return middle - 0.55 * span, middle + 0.55 * span


def robust_limits(np, arrays, minimum_span):
    """(lo, hi, clipped): the y range of the finite values of `arrays`, padded; when the full
    range is more than ROBUST_RATIO times the 1st..99th percentile range (a diverging run),
    that percentile range instead, and clipped True."""
    values = np.concatenate([a[np.isfinite(a)] for a in arrays])
    if values.size == 0:
        return -minimum_span, minimum_span, False
    lo, hi = float(values.min()), float(values.max())
    p_lo, p_hi = (float(v) for v in np.percentile(values, [1.0, 99.0]))
    if hi - lo > ROBUST_RATIO * max(p_hi - p_lo, minimum_span):
        return (*padded(p_lo, p_hi, minimum_span), True)
    return (*padded(lo, hi, minimum_span), False)


class Figure:
    """The shared furniture: time axis, contact and step markers, legends, title, and the
    curves decimated for drawing. `panels`: how many axes, stacked; share_x: whether they
    share the time axis (not for a zoom panel)."""

    def __init__(self, ctx, runs, title, ylabel, panels=1, share_x=True):
        self.ctx = ctx
        self.runs = runs
        self.multi = len(runs) > 1
        width = ctx.width_in or DEFAULT_SIZE_IN["multi" if self.multi else "single"]
        height = ctx.height_in or DEFAULT_SIZE_IN["two_rows" if panels > 1 else "one_row"]
        self.columns = width * DPI  # pixel columns of the whole figure: the decimation's
        self.fig = ctx.MplFigure(figsize=(width, height), layout="constrained")
        axes = self.fig.subplots(panels, 1, sharex=share_x, squeeze=False)
        self.axes = list(axes[:, 0])
        self.ax = self.axes[0]
        subject = "" if self.multi else f": {runs[0].label}"
        if not ctx.no_title:
            if panels > 1:
                self.fig.suptitle(title + subject, fontsize="large")
            else:
                self.ax.set_title(title + subject)
        self.ax.set_ylabel(ylabel)
        for ax in self.axes if not share_x else self.axes[-1:]:
            ax.set_xlabel("time t (s)")
        self.entries = []  # legend entries of the quantities: (label, style, colour)
        self.event_axes = list(self.axes)  # the axes that get the contact and step lines

    def caption(self, ax, text):
        """A panel's small title, left; none with --no-title (the paper's caption says it)."""
        if not self.ctx.no_title:
            ax.set_title(text, loc="left", fontsize="small")

    def colour(self, k, single):
        return single if not self.multi else RUN_COLOURS[k % len(RUN_COLOURS)]

    def entry(self, label, style, colour):
        if not any(e[0] == label for e in self.entries):
            self.entries.append((label, style, colour))

    def plot(self, ax, k, t, y, kind, label, single_colour, span=None):
        """One curve of run k (over span = (t0, t1) only, if given), decimated. References and
        commands are drawn over the measured curve, so that they stay visible where the
        tracking is tight. With several runs, the measured curve carries the run's marker."""
        if span is not None:
            part = window(self.ctx.np, t, *span)
            t, y = t[part], y[part]
        t, y = envelope(self.ctx.np, t, y, self.columns)
        kw = dict(STYLE[kind])
        if self.multi and kind == "measured" and len(t):
            kw.update(marker=RUN_MARKERS[k % len(RUN_MARKERS)], markevery=self.mark_every(k, t))
        ax.plot(t, y, color=self.colour(k, single_colour),
                zorder=2 if kind == "measured" else 3, **kw)
        self.entry(label, STYLE[kind], single_colour)

    def same_command(self, data):
        """True for a single run whose command is its reference (no force loop): one curve
        then shows both. With several runs every curve is drawn."""
        return not self.multi and self.ctx.np.array_equal(data["z_cmd"], data["z_ref"])

    def mark_every(self, k, t):
        """About ten markers per curve, staggered between runs so that they do not overlap."""
        np = self.ctx.np
        span = t[-1] - t[0]
        times = t[0] + (np.arange(10) + (k + 1) / (len(self.runs) + 1)) * span / 10
        return sorted(set(int(i) for i in np.searchsorted(t, times) if i < len(t)))

    def ceiling(self, ax, values, label):
        """Horizontal line(s) at the ceiling: one if every run has the same."""
        if len(set(values)) == 1:
            ax.axhline(values[0], color=CEILING_GREY, zorder=1, **CEILING_STYLE)
        else:
            for k, v in enumerate(values):
                ax.axhline(v, color=self.colour(k, CEILING_GREY), zorder=1, **CEILING_STYLE)
        self.entry(label, CEILING_STYLE, CEILING_GREY)

    def limit(self, ax, arrays, minimum_span, what):
        """The y range of `ax` from `arrays` (robust_limits); when the data leaves it, a note in
        the panel says so and how far it goes."""
        np = self.ctx.np
        lo, hi, clipped = robust_limits(np, arrays, minimum_span)
        ax.set_ylim(lo, hi)
        if clipped:  # said in the legend, which is placed clear of the data
            values = np.concatenate([a[np.isfinite(a)] for a in arrays])
            self.entry(f"off scale: {what} spans {float(values.min()):.4g} to "
                       f"{float(values.max()):.4g} (diverging run?)", NOTE_STYLE, NOTE_RED)

    def events(self):
        """The first contact (dashed) and the jumps of z_ref (dotted), on the event panels."""
        contacts = [r.contact for r in self.runs if r.contact is not None]
        stepped = False
        for k, run in enumerate(self.runs):
            steps = run.steps
            stepped |= bool(steps)
            for ax in self.event_axes:
                if run.contact is not None:
                    ax.axvline(run.contact, color=self.colour(k, CONTACT_GREY), zorder=1,
                               **CONTACT_STYLE)
                for s in steps:
                    ax.axvline(s, color=self.colour(k, STEP_GREY), zorder=1, **STEP_STYLE)
        if contacts:
            when = "" if self.multi else f" at {contacts[0]:.3f} s"
            self.entry(f"first contact{when}", CONTACT_STYLE, CONTACT_GREY)
        if stepped:
            self.entry("step of z_ref", STEP_STYLE, STEP_GREY)

    def finish(self, legend_loc="best", xlim=None):
        Line2D = self.ctx.Line2D
        self.events()
        if xlim is None:
            xlim = (min(float(r.data["t"][0]) for r in self.runs),
                    max(float(r.data["t"][-1]) for r in self.runs))
        if xlim[1] > xlim[0]:
            self.ax.set_xlim(*xlim)
        if not self.multi:
            handles = [Line2D([], [], color=c, **s) for _, s, c in self.entries]
            if self.fig.get_figwidth() < NARROW_IN:
                # A column-wide figure has no room for the legend over the data: above the
                # top panel, in two columns (constrained layout makes room for it).
                self.ax.legend(handles, [e[0] for e in self.entries], loc="lower left",
                               bbox_to_anchor=(0.0, 1.02, 1.0, 0.1), mode="expand", ncol=2,
                               borderaxespad=0.0, handlelength=1.8)
            else:
                self.ax.legend(handles, [e[0] for e in self.entries], loc=legend_loc)
            return self.fig
        # Several runs: which run (colour, marker) and which quantity (line style), outside.
        runs = [Line2D([], [], color=self.colour(k, None), marker=RUN_MARKERS[k % len(RUN_MARKERS)],
                       **STYLE["measured"]) for k in range(len(self.runs))]
        legend = self.ax.legend(runs, [r.label for r in self.runs], title="run",
                                loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
        self.ax.add_artist(legend)
        styles = [Line2D([], [], color=c if c.startswith("0.") else "0.15", **s)
                  for _, s, c in self.entries]
        self.axes[-1].legend(styles, [e[0] for e in self.entries], loc="lower left",
                             bbox_to_anchor=(1.02, 0.0), borderaxespad=0)
        return self.fig


def step_zoom(runs):
    """(t0, t1) of Fig. 5's zoom panel: around the first step of z_ref of any run, from span/120
    before it to span/24 after (0.5 s and 2.5 s in a 60 s run), or None without a step."""
    steps = [r.steps[0] for r in runs if r.steps]
    if not steps:
        return None
    span = max(float(r.data["t"][-1] - r.data["t"][0]) for r in runs)
    return min(steps) - span / 120.0, max(steps) + span / 24.0


def fig5_altitude(ctx, runs):
    """The paper's Fig. 5: the altitude against its reference and command, and the ceiling;
    below, a zoom on the first step of the reference (a 2 cm step is invisible at 5 m)."""
    np = ctx.np
    zoom = step_zoom(runs)
    f = Figure(ctx, runs, "Altitude tracking", "altitude z (m)", panels=2 if zoom else 1,
               share_x=False)
    panels = [(f.ax, None)] + ([(f.axes[1], zoom)] if zoom else [])
    for ax, span in panels:
        for k, run in enumerate(runs):
            d = run.data
            f.plot(ax, k, d["t"], d["z"], "measured", "altitude z", MEASURED, span)
            if f.same_command(d):
                f.plot(ax, k, d["t"], d["z_ref"], "reference",
                       "reference z_ref = command z_cmd", REFERENCE, span)
            else:
                f.plot(ax, k, d["t"], d["z_ref"], "reference", "reference z_ref",
                       REFERENCE, span)
                f.plot(ax, k, d["t"], d["z_cmd"], "command", "command z_cmd", COMMAND,
                       span)
        ceilings = [r.ceiling for r in runs]
        f.ceiling(ax, ceilings, f"ceiling z_e = {ceilings[0]:g} m"
                  if len(set(ceilings)) == 1 else "ceiling z_e")
    f.limit(f.ax, [r.data[k] for r in runs for k in ("z", "z_ref")] +
            [np.array([r.ceiling for r in runs])], 1e-3, "altitude z")
    if zoom:
        # The zoom's y range: the altitude and its reference there (the command may run off).
        parts = [(r.data[k][window(np, r.data["t"], *zoom)]) for r in runs for k in ("z", "z_ref")]
        step = max(abs(float(p.max() - p.min())) for p in parts)
        f.limit(f.axes[1], parts, max(step, 1e-3), "altitude z")
        f.axes[1].set_xlim(*zoom)
        f.axes[1].set_ylabel("z (m)")
        f.caption(f.axes[1], "zoom: the step of z_ref")
    return f.finish(legend_loc="lower right")


def has_force_reference(np, run):
    return bool(np.any(run.data["f_desired"] != 0.0))


def touches(np, run):
    return run.contact is not None or bool(np.any(run.data["f_contact"] != 0.0))


def fig6a_force(ctx, runs):
    """The paper's Fig. 6a: the contact force against the desired force; below, the first
    second of contact (the impact, a spike of tens of ms, is one pixel at full scale)."""
    np = ctx.np
    contacts = [r.contact for r in runs if r.contact is not None]
    zoom = (min(contacts) - CONTACT_LEAD_S, max(contacts) + CONTACT_ZOOM_S) if contacts else None
    f = Figure(ctx, runs, "Contact force", "contact force f (N)", panels=2 if zoom else 1,
               share_x=False)
    panels = [(f.ax, None)] + ([(f.axes[1], zoom)] if zoom else [])
    for ax, span in panels:
        for k, run in enumerate(runs):
            d = run.data
            f.plot(ax, k, d["t"], d["f_contact"], "measured", "contact force f_e", MEASURED,
                   span)
            f.plot(ax, k, d["t"], d["f_desired"], "reference", "desired force f_d", REFERENCE,
                   span)
    forces = [r.data[k] for r in runs for k in ("f_contact", "f_desired")]
    f.limit(f.ax, forces + [np.zeros(1)], 0.1, "force f")
    if zoom:
        parts = [r.data[k][window(np, r.data["t"], *zoom)] for r in runs
                 for k in ("f_contact", "f_desired")]
        f.limit(f.axes[1], parts + [np.zeros(1)], 0.1, "force f")
        f.axes[1].set_xlim(*zoom)
        f.axes[1].set_ylabel("f (N)")
        f.caption(f.axes[1], f"zoom: the first {CONTACT_ZOOM_S:g} s of contact")
    return f.finish()


def zoom_window(np, run):
    """(start index of the plot, start index of the data that sets the y range) for Fig. 6b.
    The plot starts when z and z_ref are both within ZOOM_BAND_M of the ceiling (the end of
    the approach), the y range once z has then reached z_ref (so that the climb through the
    band does not set it). 0 where that never happens."""
    d = run.data
    near = (np.abs(d["z"] - run.ceiling) <= ZOOM_BAND_M) & \
           (np.abs(d["z_ref"] - run.ceiling) <= ZOOM_BAND_M)
    if not near.any():
        return 0, 0
    start = int(np.argmax(near))
    gap = d["z"][start:] - d["z_ref"][start:]
    reached = gap * (1.0 if gap[0] >= 0 else -1.0) <= 0.0
    return start, start + int(np.argmax(reached)) if reached.any() else start


def comes_near(np, run):
    d = run.data
    return bool(np.any((np.abs(d["z"] - run.ceiling) <= ZOOM_BAND_M) &
                       (np.abs(d["z_ref"] - run.ceiling) <= ZOOM_BAND_M)))


def fig6b_altitude_zoom(ctx, runs):
    """The paper's Fig. 6b: altitude, reference and command relative to the ceiling, in mm.
    When the command goes far beyond the altitude (the force loop raises it), it gets its own
    panel below, so that the millimetres of the altitude stay readable."""
    np = ctx.np
    windows = [zoom_window(np, r) for r in runs]
    mm = [{k: 1e3 * (r.data[k] - r.ceiling) for k in ("z", "z_ref", "z_cmd")} for r in runs]

    def extent(keys):
        values = [m[k][w[1]:] for m, w in zip(mm, windows) for k in keys]
        lo, hi, _ = robust_limits(np, values, 0.0)
        return lo, hi

    tracked = extent(("z", "z_ref"))
    command = extent(("z_cmd",))
    together = (min(tracked[0], command[0]), max(tracked[1], command[1]))
    apart = together[1] - together[0] > 2.0 * max(tracked[1] - tracked[0], 1.0)
    f = Figure(ctx, runs, "Altitude near the ceiling", "z − z_e (mm)",
               panels=2 if apart else 1)
    top, bottom = f.axes[0], f.axes[-1]
    for k, m in enumerate(mm):
        t = runs[k].data["t"]
        f.plot(top, k, t, m["z"], "measured", "altitude z − z_e", MEASURED)
        if f.same_command(runs[k].data):
            f.plot(top, k, t, m["z_ref"], "reference",
                   "reference z_ref − z_e = command z_cmd − z_e", REFERENCE)
            continue
        f.plot(top, k, t, m["z_ref"], "reference", "reference z_ref − z_e", REFERENCE)
        f.plot(bottom, k, t, m["z_cmd"], "command", "command z_cmd − z_e", COMMAND)
    for ax in f.axes:
        f.ceiling(ax, [0.0], "ceiling, z = z_e")
    tracked_data = [m[k][w[1]:] for m, w in zip(mm, windows) for k in ("z", "z_ref")]
    command_data = [m["z_cmd"][w[1]:] for m, w in zip(mm, windows)]
    if apart:
        f.limit(top, tracked_data, 1.0, "z - z_e (mm)")
        bottom.set_ylabel("command z_cmd − z_e (mm)")
        f.limit(bottom, command_data + [np.zeros(1)], 1.0, "z_cmd - z_e (mm)")
    else:
        f.limit(top, tracked_data + command_data, 1.0, "z - z_e (mm)")
    xlim = (min(float(r.data["t"][w[0]]) for r, w in zip(runs, windows)),
            max(float(r.data["t"][-1]) for r in runs))
    return f.finish(xlim=xlim)


def wrapped(np, angle):
    """The angle in [-pi, pi) rad."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def yaw_moves(np, run):
    d = run.data
    return any(float(np.ptp(d[k])) > NO_YAW_MOTION_RAD for k in ("yaw", "yaw_ref"))


def fig6c_yaw(ctx, runs):
    """The paper's Fig. 6c: yaw against its reference while the force is regulated; below,
    the yaw error in mrad (at full scale the two curves overlap)."""
    np = ctx.np
    f = Figure(ctx, runs, "Yaw tracking", "yaw ψ (rad)", panels=2)
    for k, run in enumerate(runs):
        d = run.data
        f.plot(f.ax, k, d["t"], d["yaw"], "measured", "yaw ψ", MEASURED)
        f.plot(f.ax, k, d["t"], d["yaw_ref"], "reference", "reference ψ_ref", REFERENCE)
        f.plot(f.axes[1], k, d["t"], 1e3 * wrapped(np, d["yaw"] - d["yaw_ref"]), "measured",
               "yaw error ψ − ψ_ref", ERROR)
    f.limit(f.ax, [r.data[k] for r in runs for k in ("yaw", "yaw_ref")], 1e-3, "yaw")
    errors = [1e3 * wrapped(np, r.data["yaw"] - r.data["yaw_ref"]) for r in runs]
    f.limit(f.axes[1], errors + [np.zeros(1)], 1e-6, "yaw error (mrad)")
    f.axes[1].set_ylabel("ψ − ψ_ref (mrad)")
    return f.finish()


# name: (draw, whether the figure carries information for a run, why not)
DRAW = {
    "fig5_altitude": (fig5_altitude, None, None),
    "fig6a_force": (fig6a_force, lambda np, r: has_force_reference(np, r) and touches(np, r),
                    "no run has both a force reference (f_desired) and contact"),
    "fig6b_altitude_zoom": (fig6b_altitude_zoom, comes_near,
                            f"no run comes within {ZOOM_BAND_M * 1e3:g} mm of the ceiling"),
    "fig6c_yaw": (fig6c_yaw, yaw_moves,
                  f"no yaw motion (yaw and yaw_ref vary by at most {NO_YAW_MOTION_RAD:g} rad)"),
}


def chosen_figures(np, runs, named):
    """([figure names to draw], [(skipped name, why)]): those named, or else every figure that
    carries information for at least one run."""
    if named is not None:
        return [n for n in FIGURES if n in named], []
    draw, skipped = [], []
    for name in FIGURES:
        _, informative, why = DRAW[name]
        if informative is None or any(informative(np, r) for r in runs):
            draw.append(name)
        else:
            skipped.append((name, why))
    return draw, skipped


def render(ctx, runs, names, formats, team):
    """The figures `names`, each in `formats`, as (file name, bytes), in memory: every n-th
    figure in each process of the team (Team.gather)."""
    drawn = team.gather(lambda i: render_figure(ctx, runs, names[i], formats), len(names))
    return [f for files in drawn for f in files]


def render_figure(ctx, runs, name, formats):
    """One figure in each of `formats`, as [(file name, bytes)]."""
    files = []
    fig = DRAW[name][0](ctx, runs)
    # The figure keeps its size (--width-in, --height-in): constrained layout fits the
    # axes, labels and legends into it, including the legends outside the axes with
    # several runs. (A tight bounding box would change the size and draw twice.)
    for fmt in formats:
        buffer = io.BytesIO()
        fig.savefig(buffer, format=fmt, dpi=DPI, metadata=METADATA[fmt])
        files.append((f"{name}.{fmt}", buffer.getvalue()))
        fig.set_layout_engine("none")  # laid out once: every format keeps the first's layout
    return files


class Context:
    def __init__(self, args, np, matplotlib, MplFigure, Line2D, Legend):
        self.np, self.matplotlib, self.MplFigure = np, matplotlib, MplFigure
        self.Line2D, self.Legend = Line2D, Legend
        self.no_title = args.no_title
        self.width_in, self.height_in = args.width_in, args.height_in


def main(argv):
    args = parse_args(argv)
    runs = []
    for k, directory in enumerate(args.run_dirs):
        label = args.label[k] if k < len(args.label) else \
            os.path.basename(os.path.normpath(os.path.abspath(directory)))
        runs.append(Run(directory, label))
    for run in runs:
        run.check()
    if len(runs) == 1 and not args.label and runs[0].scenario:
        runs[0].label = runs[0].scenario
    # One process per idle CPU from here, each importing, reading and choosing for itself and
    # drawing its share of the figures; this one prints and writes (Team).
    team = Team()
    return team.run(lambda: plot(args, runs, team))


def plot(args, runs, team):
    ctx = Context(args, *import_plotting_runs())
    style_runs(ctx.matplotlib, args.font_size)
    for run in runs:
        run.load(ctx.np)
        run.steps = reference_steps(ctx.np, run.data["t"], run.data["z_ref"])
    names, skipped = chosen_figures(ctx.np, runs, args.figures)
    if team.rank == 0:
        for name, why in skipped:
            print(f"skipped {name}: {why} (name it in --figures to draw it)")
        sys.stdout.flush()
    files = render(ctx, runs, names, args.format, team)
    publish(files, args.stage, args.out or args.run_dirs[0])
    return 0


if __name__ == "__main__":
    run_main(main)
