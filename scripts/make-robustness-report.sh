#!/bin/sh
# Regenerates docs/robustness.md's figures (docs/robustness/figures/) and its table of the
# issue-16 targets (the block between <!-- targets:begin --> and <!-- targets:end -->), from
# four sweeps: the paper's controller (paper-force) and the hybrid mode (force-robust), each over
# k_e x true ceiling height and k_e x f_d; and the block between <!-- offset:begin --> and
# <!-- offset:end --> from two more: press-offset-tool over k_e x mu_static, under position
# control (the built-in) and the paper's attitude structure. About 20 s of sweeps and 40 s of
# drawing.
# Usage: scripts/make-robustness-report.sh [path/to/quadforce]   (run from the repository root)
set -eu
bin=${1:-build/release/src/quadforce/cli/quadforce}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
figures=docs/robustness/figures
stiffness="environment.surface.stiffness=100:100000:7:log"
height="environment.surface.distance=4.95:5.05:5"
force="references.force=1:20:5:log"
for scenario in paper-force force-robust; do
  "$bin" sweep "$scenario" --param "$stiffness" --param "$height" --out "$work/$scenario-height" >/dev/null
  "$bin" sweep "$scenario" --param "$stiffness" --param "$force" --out "$work/$scenario-force" >/dev/null
  "$bin" plot "$work/$scenario-height" --x environment.surface.stiffness \
    --y environment.surface.distance --metric force_settling_after_contact_s \
    --metric impact_peak_force_N --metric contact_losses --out "$work/fig-$scenario-height" >/dev/null
  "$bin" plot "$work/$scenario-force" --x environment.surface.stiffness --y references.force \
    --metric force_settling_after_contact_s --metric impact_peak_force_N \
    --out "$work/fig-$scenario-force" >/dev/null
done
# The offset tool: k_e x the breakaway coefficient; mu_kinetic 0.1 throughout (it must not
# exceed mu_static; a tool that holds never uses it).
mu="environment.surface.friction.static=0.1:1.0:4"
for structure in position attitude; do
  "$bin" sweep press-offset-tool --set "controller.horizontal=$structure" \
    --set environment.surface.friction.kinetic=0.1 --param "$stiffness" --param "$mu" \
    --out "$work/offset-$structure" >/dev/null
  "$bin" plot "$work/offset-$structure" --x environment.surface.stiffness \
    --y environment.surface.friction.static --metric tool_lateral_drift_m \
    --metric force_settling_after_contact_s --out "$work/fig-offset-$structure" >/dev/null
  "$bin" sweep press-offset-tool --set "controller.horizontal=$structure" \
    --set "environment.surface.friction={static: 0, kinetic: 0}" --param "$stiffness" \
    --out "$work/offset-$structure-frictionless" >/dev/null
done
rm -rf "$figures"
mkdir -p "$figures"
for d in "$work"/fig-*; do
  name=${d##*/fig-}
  # PNG only in the docs (the SVGs of the hatched maps are 0.6 MB each; the plot command
  # writes both).
  for f in "$d"/*.png; do cp "$f" "$figures/$name--${f##*/}"; done
done
python3 - docs/robustness.md "$work" <<'PY'
import csv, math, re, sys
path, work = sys.argv[1], sys.argv[2]
F_D = 5.0  # N: the target's f_d (the k_e x height maps)

def rows(name):
    with open(f"{work}/{name}/results.csv", newline="") as f:
        return list(csv.DictReader(f))

def num(r, key):
    return float(r[key]) if r[key] != "" else None

def targets(name):
    rs = rows(name)
    contact = sum(r["contact_time_s"] != "" for r in rs)
    settle = [num(r, "force_settling_after_contact_s") for r in rs]
    impact = [num(r, "impact_peak_force_N") for r in rs]
    ok_settle = sum(s is not None and s <= 2.0 for s in settle)
    ok_impact = sum(i is not None and i <= 1.3 * F_D for i in impact)
    losses = [int(r["contact_losses"]) for r in rs if r["contact_losses"] != ""]
    tilt = max(float(r["max_tilt_rad"]) for r in rs)
    all_ok = sum(
        r["contact_time_s"] != "" and s is not None and s <= 2.0 and i is not None
        and i <= 1.3 * F_D and r["contact_losses"] == "0" and float(r["max_tilt_rad"]) < 0.05
        for r, s, i in zip(rs, settle, impact))
    statuses = {}
    for r in rs:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    worst = lambda xs: "none settles" if all(x is None for x in xs) else (
        f"{max(x for x in xs if x is not None):.3g}" + (" (some null)" if None in xs else ""))
    n = len(rs)
    return [f"{contact}/{n}", f"{ok_impact}/{n} (worst {worst(impact)} N)",
            f"{ok_settle}/{n} (worst {worst(settle)} s)",
            f"{sum(l == 0 for l in losses)}/{n} (most {max(losses) if losses else 0})",
            f"{tilt:.2g}", f"{all_ok}/{n}",
            ", ".join(f"{v} {k}" for k, v in sorted(statuses.items()))]

def force_map(name):
    rs = rows(name)
    settle = [num(r, "force_settling_after_contact_s") for r in rs]
    ratio = [num(r, "impact_peak_force_N") / float(r["references.force"])
             if r["impact_peak_force_N"] != "" else None for r in rs]
    good = sum(s is not None and s <= 2.0 and q is not None and q <= 1.3 and r["contact_losses"] == "0"
               for r, s, q in zip(rs, settle, ratio))
    worst = max(q for q in ratio if q is not None) if any(q is not None for q in ratio) else math.nan
    statuses = {}
    for r in rs:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    return f"{good}/{len(rs)} meet settle <= 2 s, peak <= 1.3 f_d, no loss (worst peak {worst:.3g} f_d; " + \
        ", ".join(f"{v} {k}" for k, v in sorted(statuses.items())) + ")"

head = ["controller", "first contact", "impact peak <= 1.3 f_d", "settled <= 2 s after contact",
        "no contact loss", "max tilt (rad)", "all targets", "status"]
lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
for label, name in (("paper (paper-force)", "paper-force-height"),
                    ("hybrid (force-robust)", "force-robust-height")):
    lines.append("| " + " | ".join([label] + targets(name)) + " |")
lines.append("")
lines.append("k_e x f_d (1 to 20 N, 5 log-spaced values; ceiling at its expected 5 m):")
lines.append("")
for label, name in (("paper (paper-force)", "paper-force-force"),
                    ("hybrid (force-robust)", "force-robust-force")):
    lines.append(f"- {label}: {force_map(name)}")
block = "<!-- targets:begin -->\n" + "\n".join(lines) + "\n<!-- targets:end -->\n"
docs = open(path, encoding="utf-8").read()
if "<!-- targets:begin -->" not in docs:
    sys.exit(f"{path} has no <!-- targets:begin --> block")
docs = re.sub(r"(?ms)^<!-- targets:begin -->\n.*?^<!-- targets:end -->\n", lambda _: block, docs)

def offset(name):
    rs = rows(name)
    n = len(rs)
    drift = [num(r, "tool_lateral_drift_m") for r in rs]
    held = sum(d is not None and d <= 0.01 for d in drift)
    settled = sum(r["force_settling_time_from_start_s"] != "" for r in rs)
    statuses = {}
    for r in rs:
        statuses[r["status"]] = statuses.get(r["status"], 0) + 1
    worst = max((d for d in drift if d is not None), default=math.nan)
    tilt = max(float(r["max_tilt_rad"]) for r in rs)
    slip = max(float(r["slip_time_s"]) for r in rs)
    return [f"{held}/{n}", f"{worst:.3g}", f"{settled}/{n}", f"{slip:.3g}", f"{tilt:.2g}",
            ", ".join(f"{v} {k}" for k, v in sorted(statuses.items()))]

head = ["structure", "drift <= 0.01 m", "worst drift (m)", "force settled", "most slip (s)",
        "max tilt (rad)", "status"]
lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
for label, name in (("position control (press-offset-tool)", "offset-position"),
                    ("paper's structure (controller.horizontal attitude)", "offset-attitude"),
                    ("position control, frictionless (7 k_e)", "offset-position-frictionless"),
                    ("paper's structure, frictionless (7 k_e)", "offset-attitude-frictionless")):
    lines.append("| " + " | ".join([label] + offset(name)) + " |")
block = "<!-- offset:begin -->\n" + "\n".join(lines) + "\n<!-- offset:end -->\n"
if "<!-- offset:begin -->" not in docs:
    sys.exit(f"{path} has no <!-- offset:begin --> block")
docs = re.sub(r"(?ms)^<!-- offset:begin -->\n.*?^<!-- offset:end -->\n", lambda _: block, docs)
open(path, "w", encoding="utf-8").write(docs)
print(f"{path}: targets and offset tables written")
PY
echo "figures in $figures"
