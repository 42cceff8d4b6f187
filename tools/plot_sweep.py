#!/usr/bin/env python3
"""Maps of a quadforce sweep: a metric of results.csv over one or two swept params.

    plot_sweep.py SWEEP_DIR --x KEY [--y KEY] --metric NAME [--metric NAME...] [--out DIR]

SWEEP_DIR holds results.csv and sweep.yaml as written by `quadforce sweep` (docs/sweeps.md).
Writes, as PNG (150 dpi) and SVG, into DIR (default SWEEP_DIR), for each --metric:

    map_METRIC__X__Y    with --y: a heatmap of METRIC over the params X and Y, one cell per
                        grid point; each run whose status is not ok marked by its hatch
                        (diverged, unstable, no_contact, rejected), a null metric in its own
                        colour ("none"); one panel per value of any other swept param
    line_METRIC__X      without --y: METRIC against X, one line per combination of the other
                        swept params, each run's status by its marker; a null metric as a
                        marker on the bottom edge

An axis is logarithmic where the sweep's range was `start:stop:count:log` or
`loguniform:lo:hi` (sweep.yaml). A param whose values are not numbers (a word such as `error`)
is an axis of categories.

The quadforce binary embeds this file and runs it as `PYTHON -c <this text> ARGS...`
(`quadforce plot SWEEP_DIR ...`); it can also be run by itself with the same arguments. The
output is deterministic. Errors go to stderr as "quadforce: error: ...", with exit status 1
(2 for usage errors), and leave no figure behind.
"""

import argparse
import csv
import io
import json
import math
import os
import re
import sys

if "PlotError" not in globals():
    # Run by itself from tools/: plot_common.py beside this file (see plot_runs.py).
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from plot_common import LABEL_STYLE, Parser, PlotError, import_plotting, publish, \
        run_main, style_matplotlib

ADVICE = ("quadforce plot needs Python 3 with matplotlib: install Debian's python3-matplotlib "
          "(scripts/install-deps.sh does it), or set QUADFORCE_PYTHON")

# results.csv's columns that are not metrics (docs/sweeps.md).
NOT_METRICS = ("run", "status", "message")
# How each status other than ok is drawn: a hatch over its cell, a marker on a line.
STATUS_STYLE = {
    "diverged": {"hatch": "xxx", "marker": "X", "label": "diverged"},
    "unstable": {"hatch": "///", "marker": "v", "label": "unstable"},
    "no_contact": {"hatch": "ooo", "marker": "o", "label": "no contact"},
    "drifted": {"hatch": "\\\\\\", "marker": "D", "label": "drifted"},
    "rejected": {"hatch": "...", "marker": "s", "label": "rejected (value refused)"},
}
STATUSES = ("ok",) + tuple(STATUS_STYLE)
NONE_COLOUR = "#d9d9d9"  # a cell whose metric is null
HATCH_COLOUR = "0.15"
LINE_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
                "#17becf", "#bcbd22", "#7f7f7f")
MAX_PANELS = 12
MAX_TICKS = 10  # an axis with at most this many values is ticked at each
MAX_CELL_LABELS = 15  # a map at most this many cells wide and high prints each cell's value
UNITS = (("_N_per_m", "N/m"), ("_N_s_per_m", "N s/m"), ("_rad_s", "rad/s"), ("_rad", "rad"),
         ("_s", "s"), ("_N", "N"), ("_m", "m"))


def parse_args(argv):
    p = Parser(prog="quadforce plot", description="Maps of a sweep as PNG and SVG.")
    p.add_argument("sweep_dir", metavar="SWEEP_DIR",
                   help="directory written by `quadforce sweep` (results.csv, sweep.yaml)")
    p.add_argument("--x", required=True, metavar="KEY", help="swept param along x")
    p.add_argument("--y", metavar="KEY", help="swept param along y: a heatmap")
    p.add_argument("--metric", action="append", required=True, metavar="NAME",
                   help="column of results.csv to draw; repeatable")
    p.add_argument("--out", metavar="DIR", help="output directory (default: SWEEP_DIR)")
    p.add_argument("--stage", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.y is not None and args.y == args.x:
        raise PlotError(f"--x and --y are both {args.x}: a map needs two different params")
    if len(set(args.metric)) != len(args.metric):
        raise PlotError("--metric: the same metric given twice")
    return args


def unquote(text, where):
    """A YAML double-quoted scalar as sweep.yaml writes it (or a plain one)."""
    text = text.strip()
    if not text.startswith('"'):
        return text
    try:
        return json.loads(text)
    except ValueError:
        raise PlotError(f"{where}: cannot read the quoted value {text}") from None


def read_params(path):
    """[(key, spec)] of sweep.yaml's `params` block, in order."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().split("\n")
    except FileNotFoundError:
        raise PlotError(f"{path}: no such file (a sweep directory holds results.csv and "
                        "sweep.yaml, written by `quadforce sweep`)") from None
    except (OSError, UnicodeDecodeError) as e:
        raise PlotError(f"{path}: cannot read: {e}") from None
    params, inside, key = [], False, None
    for n, line in enumerate(lines, start=1):
        if re.match(r"^params:", line):
            inside = True
            continue
        if not inside:
            continue
        m = re.match(r"^  - key: (.*)$", line)
        if m:
            key = unquote(m.group(1), f"{path}:{n}")
            continue
        m = re.match(r"^    spec: (.*)$", line)
        if m and key is not None:
            params.append((key, unquote(m.group(1), f"{path}:{n}")))
            key = None
            continue
        if line and not line.startswith(" "):
            break
    if not params:
        raise PlotError(f"{path}: no params (expected the `params:` list of keys and specs "
                        "that `quadforce sweep` writes)")
    return params


def is_log(spec):
    """A log range start:stop:count:log, or a log-uniform draw loguniform:lo:hi (lo > 0)."""
    return re.fullmatch(r"[^:]*:[^:]*:[^:]*:\s*log\s*", spec) is not None or \
        spec.strip().startswith("loguniform:")


def is_random(spec):
    return spec.strip().startswith(("uniform:", "loguniform:", "normal:"))


def number(text):
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def unit_of(name):
    for suffix, unit in UNITS:
        if name.endswith(suffix):
            return unit
    return None


def compact(v):
    """v to 4 significant digits, without an exponent between 1e-3 and 1e7 (31620, not
    3.162e+04)."""
    text = f"{v:.4g}"
    if "e" in text and 1e-3 <= abs(v) < 1e7:
        text = f"{float(text):f}".rstrip("0").rstrip(".")
    return text


def label_of(name):
    unit = unit_of(name)
    return f"{name} ({unit})" if unit else name


class Sweep:
    def __init__(self, directory):
        self.directory = directory
        if not os.path.exists(directory):
            raise PlotError(f"{directory}: no such sweep directory")
        if not os.path.isdir(directory):
            raise PlotError(f"{directory}: not a directory (expected a sweep directory written "
                            "by `quadforce sweep`)")
        self.params = read_params(os.path.join(directory, "sweep.yaml"))
        self.specs = dict(self.params)
        self.results = os.path.join(directory, "results.csv")
        try:
            with open(self.results, newline="", encoding="utf-8") as f:
                table = list(csv.reader(f))
        except FileNotFoundError:
            raise PlotError(f"{self.results}: no such file (a sweep directory holds results.csv "
                            "and sweep.yaml, written by `quadforce sweep`)") from None
        except (OSError, UnicodeDecodeError, csv.Error) as e:
            raise PlotError(f"{self.results}: cannot read: {e}") from None
        if not table:
            raise PlotError(f"{self.results}: empty (expected a header and one row per run)")
        self.header = table[0]
        for column in ("status",) + tuple(k for k, _ in self.params):
            if column not in self.header:
                raise PlotError(f"{self.results}: no column '{column}' (sweep.yaml sweeps it)")
        self.rows = []
        for n, row in enumerate(table[1:], start=2):
            if len(row) != len(self.header):
                raise PlotError(f"{self.results}:{n}: {len(row)} fields, the header has "
                                f"{len(self.header)}")
            record = dict(zip(self.header, row))
            if record["status"] not in STATUSES:
                raise PlotError(f"{self.results}:{n}: status '{record['status']}', expected one "
                                f"of {', '.join(STATUSES)}")
            record["_line"] = n
            self.rows.append(record)
        if not self.rows:
            raise PlotError(f"{self.results}: no runs, only the header")
        keys = set(self.specs)
        self.metrics = [c for c in self.header if c not in NOT_METRICS and c not in keys]

    def check_key(self, option, key):
        if key not in self.specs:
            raise PlotError(f"{option} {key}: not a swept param of {self.directory}; its params "
                            f"are: {', '.join(k for k, _ in self.params)}")
        if is_random(self.specs[key]):
            raise PlotError(f"{option} {key}: a random param ({self.specs[key]}) has no grid "
                            "to map; draw it with --x alone (a scatter)")

    def check_metric(self, name):
        if name not in self.metrics:
            raise PlotError(f"--metric {name}: not a column of {self.results}; its metrics "
                            f"are: {', '.join(self.metrics)}")

    def value(self, row, metric):
        """The metric of a row: a float, or None (empty: null in summary.json)."""
        text = row[metric]
        if text == "":
            return None
        v = number(text)
        if v is None:
            raise PlotError(f"{self.results}:{row['_line']}: column {metric}: expected a number "
                            f"or an empty field, got '{text}'")
        return v


class Axis:
    """The values of one param along an axis: numbers (linear or log) or categories."""

    def __init__(self, sweep, key):
        self.key = key
        self.log = is_log(sweep.specs[key])
        texts = []
        for row in sweep.rows:
            if row[key] not in texts:
                texts.append(row[key])
        numbers = [number(t) for t in texts]
        self.numeric = all(v is not None for v in numbers) and \
            (not self.log or all(v > 0 for v in numbers))
        if self.numeric:
            pairs = sorted(zip(numbers, texts))
            self.texts = [t for _, t in pairs]
            self.values = [v for v, _ in pairs]
        else:
            self.texts = texts  # in run order: the order of the param's list
            self.values = list(range(len(texts)))

    def position(self, text):
        return self.values[self.texts.index(text)]

    def edges(self, np):
        """Cell edges around each value: midpoints (geometric on a log axis)."""
        v = np.array(self.values, dtype=float)
        if not self.numeric:
            return np.arange(len(v) + 1) - 0.5
        if self.log:
            lv = np.log10(v)
            return 10 ** self._edges_of(np, lv, 0.5)
        return self._edges_of(np, v, 0.5 * max(abs(v[0]), 1.0) if len(v) == 1 else None)

    @staticmethod
    def _edges_of(np, v, lone_half_width):
        if len(v) == 1:
            return np.array([v[0] - lone_half_width, v[0] + lone_half_width])
        mid = (v[1:] + v[:-1]) / 2
        return np.concatenate(([v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]))

    def apply(self, ax, which):
        set_scale = ax.set_xscale if which == "x" else ax.set_yscale
        set_label = ax.set_xlabel if which == "x" else ax.set_ylabel
        set_ticks = ax.set_xticks if which == "x" else ax.set_yticks
        if self.log:
            set_scale("log")
        if not self.numeric or len(self.values) <= MAX_TICKS:
            # At the swept values themselves, as results.csv writes them.
            set_ticks(self.values, [self.short(t) for t in self.texts])
            if self.log:
                (ax.xaxis if which == "x" else ax.yaxis).set_minor_formatter(
                    NullFormatter())
        set_label(label_of(self.key))

    def short(self, text):
        v = number(text)
        return compact(v) if self.numeric and v is not None else text


def import_plotting_sweep():
    np, matplotlib, plt = import_plotting(ADVICE)
    from matplotlib.patches import Patch, Rectangle
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullFormatter
    globals()["NullFormatter"] = NullFormatter
    return np, matplotlib, plt, Patch, Rectangle, Line2D


def style_sweep(matplotlib):
    style_matplotlib(matplotlib, "quadforce-plot-sweep", LABEL_STYLE, {
        "axes.titlesize": 10,
        "hatch.color": HATCH_COLOUR,
        "hatch.linewidth": 0.8,
    })


def others_of(sweep, keys):
    """The other swept params and the combinations of their values, in run order."""
    others = [k for k, _ in sweep.params if k not in keys]
    combos = []
    for row in sweep.rows:
        combo = tuple(row[k] for k in others)
        if combo not in combos:
            combos.append(combo)
    return others, combos


def combo_title(others, combo):
    return ", ".join(f"{k} = {v}" for k, v in zip(others, combo))


def compact_cell(v):
    """A cell's value to 3 significant digits, as compact() does."""
    text = f"{v:.3g}"
    if "e" in text and 1e-3 <= abs(v) < 1e7:
        text = f"{float(text):f}".rstrip("0").rstrip(".")
    return text


def centre(edges, i, log):
    """The middle of cell i (geometric on a log axis)."""
    return math.sqrt(edges[i] * edges[i + 1]) if log else 0.5 * (edges[i] + edges[i + 1])


def draw_map(ctx, sweep, metric, xa, ya):
    np, plt, Patch, Rectangle = ctx["np"], ctx["plt"], ctx["Patch"], ctx["Rectangle"]
    others, combos = others_of(sweep, (xa.key, ya.key))
    if len(combos) > MAX_PANELS:
        raise PlotError(f"{len(combos)} combinations of the other swept params "
                        f"({', '.join(others)}): more than {MAX_PANELS} panels; map a sweep "
                        "with fewer, or fix them")
    cells = {}  # (combo, x text, y text) -> row
    for row in sweep.rows:
        where = (tuple(row[k] for k in others), row[xa.key], row[ya.key])
        if where in cells:
            raise PlotError(f"{sweep.results}:{row['_line']}: a second run at {xa.key} = "
                            f"{row[xa.key]}, {ya.key} = {row[ya.key]}"
                            + (f", {combo_title(others, where[0])}" if others else "") +
                            " (random draws?): a map has one run per cell; draw it with --x "
                            "alone")
        cells[where] = row
    values = [sweep.value(r, metric) for r in sweep.rows]
    finite = [v for v in values if v is not None]
    lo, hi = (min(finite), max(finite)) if finite else (0.0, 1.0)
    if hi == lo:
        lo, hi = lo - 0.5 * max(abs(lo), 1.0), hi + 0.5 * max(abs(hi), 1.0)
    n = len(combos)
    cols = min(n, 3)
    rows_n = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows_n, cols, squeeze=False, layout="constrained",
                             figsize=(4.6 * cols + 1.4, 3.9 * rows_n + 0.6))
    xe, ye = xa.edges(np), ya.edges(np)
    cmap = ctx["matplotlib"].colormaps["viridis"]
    norm = ctx["matplotlib"].colors.Normalize(vmin=lo, vmax=hi)
    seen = set()
    mesh = None
    for k, combo in enumerate(combos):
        ax = axes[k // cols][k % cols]
        grid = np.full((len(ya.values), len(xa.values)), np.nan)
        for (c, xt, yt), row in cells.items():
            if c != combo:
                continue
            v = sweep.value(row, metric)
            i, j = ya.texts.index(yt), xa.texts.index(xt)
            if v is not None:
                grid[i, j] = v
        masked = np.ma.masked_invalid(grid)
        ax.set_facecolor(NONE_COLOUR)
        mesh = ax.pcolormesh(xe, ye, masked, cmap=cmap, norm=norm, shading="flat",
                             edgecolors="white", linewidth=0.5)
        for (c, xt, yt), row in cells.items():
            if c != combo:
                continue
            i, j = ya.texts.index(yt), xa.texts.index(xt)
            if sweep.value(row, metric) is None:
                seen.add("none")
                ax.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i],
                                       facecolor=NONE_COLOUR, edgecolor="white", linewidth=0.5))
            v = sweep.value(row, metric)
            if v is not None and max(len(xa.values), len(ya.values)) <= MAX_CELL_LABELS:
                light = norm(v) < 0.6  # viridis is dark below
                ax.text(centre(xe, j, xa.log), centre(ye, i, ya.log), compact_cell(v),
                        ha="center", va="center", fontsize=7,
                        color="white" if light else "black")
            status = row["status"]
            if status in STATUS_STYLE:
                seen.add(status)
                ax.add_patch(Rectangle((xe[j], ye[i]), xe[j + 1] - xe[j], ye[i + 1] - ye[i],
                                       fill=False, hatch=STATUS_STYLE[status]["hatch"],
                                       edgecolor=HATCH_COLOUR, linewidth=0.0))
        # Cells with missing runs (a shard) stay the background colour, unhatched.
        ax.set_xlim(xe[0], xe[-1])
        ax.set_ylim(ye[0], ye[-1])
        xa.apply(ax, "x")
        ya.apply(ax, "y")
        if others:
            ax.set_title(combo_title(others, combo))
    for k in range(n, rows_n * cols):
        axes[k // cols][k % cols].set_visible(False)
    bar = fig.colorbar(mesh, ax=axes, shrink=0.9)
    bar.set_label(label_of(metric))
    fig.suptitle(f"{metric}: {os.path.basename(os.path.normpath(os.path.abspath(sweep.directory)))}",
                 fontsize=11)
    handles = []
    if "none" in seen:
        handles.append(Patch(facecolor=NONE_COLOUR, edgecolor="0.5", label="none (null metric)"))
    for status, style in STATUS_STYLE.items():
        if status in seen:
            handles.append(Patch(facecolor="white", edgecolor=HATCH_COLOUR, hatch=style["hatch"],
                                 label=style["label"]))
    if handles:
        # Below the panels (the tight bounding box takes it in).
        fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                   ncol=min(len(handles), 5), title="status")
    return fig


def draw_line(ctx, sweep, metric, xa):
    np, plt, Line2D = ctx["np"], ctx["plt"], ctx["Line2D"]
    others, combos = others_of(sweep, (xa.key,))
    fig, ax = plt.subplots(layout="constrained", figsize=(7.4 if others else 6.4, 4.0))
    seen = set()
    for k, combo in enumerate(combos):
        colour = LINE_COLOURS[k % len(LINE_COLOURS)]
        rows = [r for r in sweep.rows if tuple(r[o] for o in others) == combo]
        points = sorted(((xa.position(r[xa.key]), sweep.value(r, metric), r["status"]) for r in rows),
                        key=lambda p: p[0])
        xs = [p[0] for p in points if p[1] is not None]
        ys = [p[1] for p in points if p[1] is not None]
        random_draws = len(set(p[0] for p in points)) < len(points)
        ax.plot(xs, ys, color=colour, linestyle="none" if random_draws else "-", linewidth=1.3,
                marker=".", markersize=5 if random_draws else 3,
                label=combo_title(others, combo) if others else None)
        for x, y, status in points:
            if status in STATUS_STYLE:
                seen.add(status)
            if y is None:
                seen.add("none")
                # On the bottom edge: x in data, y in axes coordinates.
                ax.plot([x], [0.0], transform=ax.get_xaxis_transform(), clip_on=False,
                        marker=STATUS_STYLE.get(status, {"marker": "o"})["marker"],
                        markerfacecolor="none", markeredgecolor=colour, markersize=7,
                        linestyle="none")
            elif status in STATUS_STYLE:
                ax.plot([x], [y], marker=STATUS_STYLE[status]["marker"], color=colour,
                        markersize=7, linestyle="none")
    xa.apply(ax, "x")
    ax.set_ylabel(label_of(metric))
    ax.grid(True, linewidth=0.5, alpha=0.4)
    ax.set_title(f"{metric}: "
                 f"{os.path.basename(os.path.normpath(os.path.abspath(sweep.directory)))}")
    handles, labels = ax.get_legend_handles_labels()
    for status, style in STATUS_STYLE.items():
        if status in seen:
            handles.append(Line2D([], [], color="0.2", marker=style["marker"], linestyle="none",
                                  markersize=7))
            labels.append(style["label"])
    if "none" in seen:
        handles.append(Line2D([], [], color="0.2", marker="o", markerfacecolor="none",
                              linestyle="none", markersize=7))
        labels.append("none (null metric), on the bottom edge")
    if handles:
        ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  borderaxespad=0)
    return fig


def render(ctx, sweep, args):
    files = []
    xa = Axis(sweep, args.x)
    ya = Axis(sweep, args.y) if args.y else None
    for metric in args.metric:
        if ya:
            fig = draw_map(ctx, sweep, metric, xa, ya)
            name = f"map_{metric}__{args.x}__{args.y}"
        else:
            fig = draw_line(ctx, sweep, metric, xa)
            name = f"line_{metric}__{args.x}"
        for fmt, metadata in (("png", {"Software": None}),
                              ("svg", {"Date": None, "Creator": None})):
            buffer = io.BytesIO()
            fig.savefig(buffer, format=fmt, dpi=150, metadata=metadata, bbox_inches="tight",
                        pad_inches=0.05,
                        bbox_extra_artists=fig.get_default_bbox_extra_artists() + fig.legends)
            files.append((f"{name}.{fmt}", buffer.getvalue()))
            fig.set_layout_engine("none")  # laid out once: the SVG keeps the PNG's layout
        ctx["plt"].close(fig)
    return files


def main(argv):
    args = parse_args(argv)
    sweep = Sweep(args.sweep_dir)
    if args.y:  # a map: both on the grid
        sweep.check_key("--x", args.x)
        sweep.check_key("--y", args.y)
    elif args.x not in sweep.specs:  # a line or scatter: random params too
        raise PlotError(f"--x {args.x}: not a swept param of {sweep.directory}; its params "
                        f"are: {', '.join(k for k, _ in sweep.params)}")
    for metric in args.metric:
        sweep.check_metric(metric)
    np, matplotlib, plt, Patch, Rectangle, Line2D = import_plotting_sweep()
    style_sweep(matplotlib)
    ctx = {"np": np, "matplotlib": matplotlib, "plt": plt, "Patch": Patch,
           "Rectangle": Rectangle, "Line2D": Line2D}
    files = render(ctx, sweep, args)
    publish(files, args.stage, args.out or args.sweep_dir)
    return 0


if __name__ == "__main__":
    run_main(main)
