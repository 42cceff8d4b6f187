#!/usr/bin/env python3
"""Regenerates every number and figure of docs/reproduction.md.

Runs the paper scenarios and each reading of what the paper leaves open through the
`quadforce` CLI, writes docs/reproduction/results.md (the tables) and renders the figures into
docs/reproduction/figures/ with `quadforce plot`. Standard library only; deterministic.

Usage: scripts/reproduce.py [--quadforce PATH] [--out DOCS_DIR]
(`make reproduce` builds first and runs this.)
"""
import argparse
import json
import math
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAPER = {"contact_s": 10.0, "peak_N": 37.0, "settle_s": 18.0}

# (name, what it changes, --set overrides), all on the paper-literal paper-force scenario.
READINGS = [
    ("literal", "paper-literal: derivative on the error, filter from first contact, 1 kHz, "
                "ideal actuators, pure spring", []),
    ("derivative-measurement", "derivative on the measurement (no kick at the 10 s step)",
     ["controller.derivative=measurement"]),
    ("engage-at-10s", "filter acts from t = 10 s",
     ["force_control.engage.mode=at_time", "force_control.engage.time=10"]),
    ("engage-always", "filter acts from t = 0",
     ["force_control.engage.mode=always"]),
    ("sign-literal-epsilon", "z_c = eps_z added verbatim (eq. 12-13 without the sign)",
     ["force_control.correction_sign=literal_epsilon"]),
    ("euler-1ms", "filter by forward Euler at 1 ms",
     ["force_control.filter.discretisation=forward_euler"]),
    ("euler-5ms", "filter by forward Euler, control at 5 ms",
     ["force_control.filter.discretisation=forward_euler", "control_dt=0.005"]),
    ("control-2ms", "control at 500 Hz", ["control_dt=0.002"]),
    ("control-5ms", "control at 200 Hz", ["control_dt=0.005"]),
    ("control-10ms", "control at 100 Hz", ["control_dt=0.01"]),
    ("physics-0.1ms", "physics step 0.1 ms (control still 1 ms)", ["physics_dt=0.0001"]),
    ("inertia-x2", "inertia doubled", ["vehicle.inertia=[0.0256,0.0256,0.0464]"]),
    ("inertia-half", "inertia halved", ["vehicle.inertia=[0.0064,0.0064,0.0116]"]),
    ("rotor-C-x2", "rotor constant C doubled", ["vehicle.yaw_moment_coefficient=0.0766"]),
    ("thrust-0-to-2x-hover", "each rotor 0 to 4.905 N (2x hover)",
     ["vehicle.rotor.thrust_min=0", "vehicle.rotor.thrust_max=4.905"]),
    ("thrust-0-to-4x-hover", "each rotor 0 to 9.81 N (4x hover)",
     ["vehicle.rotor.thrust_min=0", "vehicle.rotor.thrust_max=9.81"]),
    ("motor-lag-20ms", "first-order motor lag 20 ms", ["vehicle.rotor.time_constant=0.02"]),
    ("motor-lag-50ms", "first-order motor lag 50 ms", ["vehicle.rotor.time_constant=0.05"]),
    ("damping-10", "ceiling damping 10 N s/m", ["environment.surface.damping=10"]),
    ("damping-30", "ceiling damping 30 N s/m", ["environment.surface.damping=30"]),
    ("damping-60", "ceiling damping 60 N s/m", ["environment.surface.damping=60"]),
]


def run(quadforce, scenario, sets, out_dir):
    """Runs one scenario; returns its summary dict, or None with the error text."""
    cmd = [str(quadforce), "run", scenario, "--out", str(out_dir)]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr.strip().removeprefix("quadforce: error: ")
    return json.loads((out_dir / "summary.json").read_text()), None


def fmt(x, digits=3):
    return "—" if x is None else f"{x:.{digits}f}"


def distance_to_paper(summary):
    """Relative distance to the paper's three facts: contact just after 10 s, a 37 N impact
    peak, settled by 18 s. Infinite without contact or settling."""
    if (summary is None or summary['force_settling_time_from_start_s'] is None or
            summary["contact_time_s"] is None):
        return math.inf
    return (abs(summary["contact_time_s"] - PAPER["contact_s"]) / PAPER["contact_s"] +
            abs(summary["impact_peak_force_N"] - PAPER["peak_N"]) / PAPER["peak_N"] +
            abs(summary['force_settling_time_from_start_s'] - PAPER["settle_s"]) / PAPER["settle_s"])


def fit_damping(quadforce, work, target_N, lo=0.0, hi=200.0, tol_N=0.05):
    """Ceiling damping (N s/m) whose impact peak equals target_N, by bisection."""
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        s, err = run(quadforce, "paper-force",
                     [f"environment.surface.damping={mid:.6g}"], work / "fit")
        if s is None:
            raise SystemExit(f"damping fit failed at {mid}: {err}")
        if abs(s["impact_peak_force_N"] - target_N) < tol_N:
            return float(f"{mid:.6g}"), s
        lo, hi = (mid, hi) if s["impact_peak_force_N"] < target_N else (lo, mid)
    raise SystemExit("damping fit did not converge")


def plot(quadforce, dirs, out, labels):
    if out.exists():
        shutil.rmtree(out)
    cmd = [str(quadforce), "plot", *map(str, dirs), "--out", str(out)]
    for label in labels:
        cmd += ["--label", label]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"plot failed: {p.stderr.strip()}")
    # The output manifest (docs/outputs.md) is for readers of a directory being written; in the
    # committed report it would only change with every regeneration (its commit id).
    (out / ".quadforce-manifest.json").unlink(missing_ok=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quadforce", default=str(ROOT / "build/release/src/quadforce/cli/quadforce"))
    ap.add_argument("--out", default=str(ROOT / "docs/reproduction"))
    args = ap.parse_args()
    quadforce = pathlib.Path(args.quadforce)
    out = pathlib.Path(args.out)
    if not quadforce.exists():
        raise SystemExit(f"{quadforce}: not built; run `make build` first")
    (out / "figures").mkdir(parents=True, exist_ok=True)

    with tempfile.TemporaryDirectory(prefix="quadforce-reproduce-") as tmp:
        work = pathlib.Path(tmp)
        lines = ["# Reproduction results (generated)", "",
                 "Generated by `scripts/reproduce.py` (`make reproduce`); do not edit by hand. "
                 "Every run is `quadforce run paper-force --set ...` with the overrides listed. "
                 f"Paper: first contact just after {PAPER['contact_s']:g} s, "
                 f"{PAPER['peak_N']:g} N peak at first contact, 5 N reached by "
                 f"{PAPER['settle_s']:g} s. Settling is the last time |f - f_d| > 5 % of f_d.", ""]

        # The two paper studies as shipped.
        alt, err = run(quadforce, "paper-altitude", [], work / "paper-altitude")
        force, err2 = run(quadforce, "paper-force", [], work / "paper-force")
        if alt is None or force is None:
            raise SystemExit(err or err2)
        z = [line.split(",") for line in (work / "paper-altitude/trajectory.csv").read_text().splitlines()]
        head = z[0]
        rows = [dict(zip(head, map(float, r))) for r in z[1:]]
        z_at = lambda t: min(rows, key=lambda r: abs(r["t"] - t))["z"]
        lines += ["## The paper studies as shipped", "",
                  "| study | quantity | paper | quadforce |", "|---|---|---|---|",
                  f"| paper-altitude | altitude at 9.9 s (first stage, 4.98 m) | reached | {z_at(9.9):.4f} m |",
                  f"| paper-altitude | altitude at 20 s (second stage, 5 m) | reached | {alt['final_z_m']:.4f} m |",
                  f"| paper-altitude | first contact / peak force (ceiling at 5 m) | not reported | "
                  f"{fmt(alt['contact_time_s'])} s / {alt['peak_force_N']:.3f} N |",
                  f"| paper-force | first contact | just after 10 s | {fmt(force['contact_time_s'])} s |",
                  f"| paper-force | peak force at first contact | 37 N | {force['impact_peak_force_N']:.2f} N at {force['impact_peak_time_s']:.3f} s |",
                  f"| paper-force | force settled to 5 N (5 % band) | by 18 s | {fmt(force['force_settling_time_from_start_s'], 2)} s |",
                  f"| paper-force | mean force over the last second | 5 N | {force['final_force_N']:.3f} N |",
                  f"| paper-force | yaw RMS error during the run | tracked | {force['yaw_rmse_rad']:.2e} rad |", ""]

        # Each reading.
        results = []
        for name, what, sets in READINGS:
            s, err = run(quadforce, "paper-force", sets, work / name)
            results.append((name, what, sets, s, err))
        damping, damped = fit_damping(quadforce, work, PAPER["peak_N"])
        damped_sets = [f"environment.surface.damping={damping:g}"]
        damped, err = run(quadforce, "paper-force", damped_sets,
                          work / "damping-fitted")
        results.append(("damping-fitted", f"ceiling damping {damping:g} N s/m, fitted so that the "
                        "impact peak is 37 N", damped_sets, damped, None))
        for name, what, sets in [
                ("damping-fitted+engage-always", "the fitted damping, filter from t = 0",
                 damped_sets + ["force_control.engage.mode=always"]),
                ("damping-fitted+motor-lag-20ms", "the fitted damping, motor lag 20 ms",
                 damped_sets + ["vehicle.rotor.time_constant=0.02"]),
                ("one-stage", "straight to 5 m from the start (no 4.98 m stage)",
                 ["references.z=5.0"]),
                ("one-stage+derivative-measurement", "one stage, derivative on the measurement",
                 ["references.z=5.0", "controller.derivative=measurement"])]:
            s, err = run(quadforce, "paper-force", sets, work / name)
            results.append((name, what, sets, s, err))

        lines += ["## Readings of what the paper leaves open", "",
                  "| reading | change | first contact (s) | impact peak (N) | at (s) | settled (s) | "
                  "final force (N) | distance to paper |", "|---|---|---|---|---|---|---|---|"]
        for name, what, sets, s, err in results:
            if s is None:
                lines.append(f"| {name} | {what} | failed: {err} | | | | | |")
                continue
            d = distance_to_paper(s)
            lines.append(f"| {name} | {what} | {fmt(s['contact_time_s'])} | {s['impact_peak_force_N']:.2f} | "
                         f"{fmt(s['impact_peak_time_s'])} | {fmt(s['force_settling_time_from_start_s'], 2)} | "
                         f"{s['final_force_N']:.3f} | {'—' if math.isinf(d) else f'{d:.2f}'} |")
        ok = [r for r in results if r[3] is not None]
        closest_peak = min(ok, key=lambda r: abs(r[3]["impact_peak_force_N"] - PAPER["peak_N"]))
        settled = [r for r in ok if r[3]['force_settling_time_from_start_s'] is not None]
        closest_settle = min(settled, key=lambda r: abs(r[3]['force_settling_time_from_start_s'] - PAPER["settle_s"]))
        closest = min(ok, key=lambda r: distance_to_paper(r[3]))
        lines += ["", "Impact peak: the largest force within 1 s of first contact. Distance to paper = "
                  "|contact - 10 s| / 10 s + |impact peak - 37 N| / 37 N + |settled - 18 s| / 18 s "
                  "(— where a run never touches or never settles).", "",
                  f"- Closest on the peak: **{closest_peak[0]}** ({closest_peak[3]['impact_peak_force_N']:.2f} N).",
                  f"- Closest on settling: **{closest_settle[0]}** "
                  f"({closest_settle[3]['force_settling_time_from_start_s']:.2f} s).",
                  f"- Closest on all three: **{closest[0]}** (distance {distance_to_paper(closest[3]):.2f}).",
                  f"- Fitted ceiling damping: {damping:g} N s/m.", ""]
        # Not readings: what the paper states would have to change to settle by 18 s.
        lines += ["## Beyond the readings: changing numbers the paper states", "",
                  "These contradict Table 2 or Q_1(s) and are shown only to locate the settling "
                  "time's cause.", "",
                  "| change | settled (s) | impact peak (N) | final force (N) |", "|---|---|---|---|"]
        for what, sets in [("filter b = 100 instead of 400", ["force_control.filter.b=100"]),
                           ("altitude kp = 150 instead of 30", ["controller.altitude.kp=150"]),
                           ("filter k = 30 instead of 1", ["force_control.filter.k=30"])]:
            s, err = run(quadforce, "paper-force", sets, work / "beyond")
            if s is None:
                lines.append(f"| {what} | failed: {err} | | |")
            else:
                lines.append(f"| {what} | {fmt(s['force_settling_time_from_start_s'], 2)} | "
                             f"{s['impact_peak_force_N']:.2f} | {s['final_force_N']:.3f} |")
        lines.append("")
        (out / "results.md").write_text("\n".join(lines) + "\n")

        # Figures: every run is sampled at its full 1 kHz, so that the impact spikes show.
        figs = out / "figures"
        plot(quadforce, [work / "paper-altitude"], figs / "paper-altitude", [])
        plot(quadforce, [work / "paper-force"], figs / "paper-force", [])
        plot(quadforce, [work / "literal", work / "one-stage"], figs / "one-vs-two-stage",
             ["two-stage", "one-stage"])
        plot(quadforce, [work / "literal", work / "derivative-measurement"], figs / "derivative-form",
             ["D on error", "D on measurement"])
        plot(quadforce, [work / "literal", work / "damping-fitted"], figs / "damped-ceiling",
             ["pure spring", f"damped, {damping:.1f} N s/m"])
        plot(quadforce, [work / "literal", work / "engage-always", work / "engage-at-10s"],
             figs / "filter-engagement", ["on contact", "always", "at 10 s"])
    print(f"wrote {out / 'results.md'} and {out / 'figures'}")


if __name__ == "__main__":
    sys.exit(main())
