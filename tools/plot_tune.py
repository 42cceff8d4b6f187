#!/usr/bin/env python3
"""Convergence figure of a `quadforce tune` search.

    plot_tune.py --csv=DIR/evaluations.csv (--stage=DIR | --out=DIR) [--title=TEXT]

Reads evaluations.csv (docs/tuning.md) and writes convergence.png (150 dpi) and
convergence.svg: the objective of every evaluation (filled: feasible; open: a constraint
violated; crosses on the top edge: penalised, the run set failed) and the best feasible
objective so far as a step line; below, when there are constraints, the largest g of every
unpenalised evaluation (feasible at g <= 0).

The quadforce binary embeds this file and runs it as `PYTHON -c <this text> ARGS...` with
--stage (the staging directory of the output, which quadforce publishes); run by itself, use
--out (the files staged inside DIR, then renamed into place). The output is deterministic:
the same CSV gives byte-identical files. Errors go to stderr as "quadforce: error: ...", with
exit status 1 (2 for usage errors).
"""

import argparse
import csv
import io
import os
import sys

if "PlotError" not in globals():
    # Run by itself from tools/: plot_common.py beside this file (see plot_runs.py).
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from plot_common import GRID_STYLE, Parser, PlotError, import_plotting, publish, run_main, \
        style_matplotlib

ADVICE = ("quadforce tune draws convergence.png with Python 3 and matplotlib: install Debian's "
          "python3-matplotlib (scripts/install-deps.sh does it), or set QUADFORCE_PYTHON")
FEASIBLE, INFEASIBLE, PENALISED, BEST = "#1f77b4", "#d62728", "0.45", "#2ca02c"


def parse_args(argv):
    # Not __doc__: in the binary's text plot_common.py comes first, so this file's docstring
    # is not the program's.
    p = Parser(prog="plot_tune.py",
               description="Convergence figure of a `quadforce tune` search.")
    p.add_argument("--csv", required=True, help="evaluations.csv of a tune")
    p.add_argument("--stage", help=argparse.SUPPRESS)
    p.add_argument("--out", help="output directory (run by itself)")
    p.add_argument("--title", default="quadforce tune")
    args = p.parse_args(argv)
    if not args.stage and not args.out:
        raise PlotError("--out DIR: where to write convergence.png and convergence.svg")
    return args


def read_evaluations(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise PlotError(f"{path}: cannot read: {e.strerror or e}") from None
    need = ("evaluation", "objective", "feasible", "best_objective", "failed_runs")
    if not rows or any(k not in rows[0] for k in need):
        raise PlotError(f"{path}: expected the columns {', '.join(need)} and at least one row")
    g_columns = [k for k in rows[0] if k.startswith("g") and k[1:].isdigit()]
    evals = []
    for r in rows:
        g = [float(r[k]) for k in g_columns]
        evals.append({
            "i": int(r["evaluation"]),
            "objective": float(r["objective"]),
            "feasible": r["feasible"] == "true",
            "penalised": int(r["failed_runs"]) > 0 or r["note"] != "",
            "best": float(r["best_objective"]) if r["best_objective"] else None,
            "g": max(g) if g else None,
        })
    return evals, bool(g_columns)


def render(evals, has_constraints, title):
    _, matplotlib, plt = import_plotting(ADVICE)
    style_matplotlib(matplotlib, "quadforce-tune", GRID_STYLE)
    rows = 2 if has_constraints else 1
    fig, axes = plt.subplots(rows, 1, figsize=(6.4, 3.0 + 2.0 * (rows - 1)), sharex=True,
                             squeeze=False, gridspec_kw={"height_ratios": [3, 2][:rows]})
    ax = axes[0][0]
    scored = [e for e in evals if not e["penalised"]]
    feasible = [e for e in scored if e["feasible"]]
    infeasible = [e for e in scored if not e["feasible"]]
    penalised = [e for e in evals if e["penalised"]]
    ax.plot([e["i"] for e in feasible], [e["objective"] for e in feasible], "o", ms=4,
            color=FEASIBLE, label="feasible")
    ax.plot([e["i"] for e in infeasible], [e["objective"] for e in infeasible], "o", ms=4,
            mfc="none", color=INFEASIBLE, label="constraint violated")
    with_best = [e for e in evals if e["best"] is not None]
    if with_best:
        xs = [e["i"] for e in with_best] + [evals[-1]["i"]]
        ys = [e["best"] for e in with_best] + [with_best[-1]["best"]]
        ax.step(xs, ys, where="post", color=BEST, linewidth=1.5, label="best feasible so far")
    if penalised:
        # On the top edge: their objective is the penalty, off any useful scale.
        top = max([e["objective"] for e in scored], default=1.0)
        bottom = min([e["objective"] for e in scored], default=0.0)
        y = top + 0.05 * (top - bottom if top > bottom else 1.0)
        ax.plot([e["i"] for e in penalised], [y] * len(penalised), "x", ms=5, color=PENALISED,
                label="penalised (a run failed)")
    ax.set_ylabel("objective")
    # The legend sits between the title and the axes: inside, it hid the penalised row on the
    # top edge (and, with many evaluations, feasible points too).
    handles, _ = ax.get_legend_handles_labels()
    ax.set_title(title, fontsize=10, pad=20)
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(handles), frameon=False,
              handletextpad=0.3, columnspacing=1.0, borderaxespad=0.2)
    if has_constraints:
        gx = axes[1][0]
        gx.plot([e["i"] for e in scored], [e["g"] for e in scored], ".", color="0.2", ms=4)
        gx.axhline(0.0, color=INFEASIBLE, linewidth=0.9, linestyle="--")
        gx.set_ylabel("largest g (<= 0: feasible)")
    axes[-1][0].set_xlabel("evaluation")
    fig.tight_layout()
    files = []
    for fmt, metadata in (("png", {"Software": None}), ("svg", {"Date": None, "Creator": None})):
        buffer = io.BytesIO()
        fig.savefig(buffer, format=fmt, dpi=150, metadata=metadata)
        files.append((f"convergence.{fmt}", buffer.getvalue()))
    plt.close(fig)
    return files


def main(argv):
    args = parse_args(argv)
    evals, has_constraints = read_evaluations(args.csv)
    files = render(evals, has_constraints, args.title)
    publish(files, args.stage, args.out or args.stage)
    return 0


if __name__ == "__main__":
    run_main(main, "plotting the convergence failed")
