"""Run the paper's force-control study from Python and plot it.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/run_and_plot.py [--out DIR]

quadforce.run() runs a whole scenario in C++, exactly as `quadforce run paper-force` does:
.trajectory is a numpy structured array with trajectory.csv's columns (bit for bit the CLI's
numbers), .summary is summary.json as a dict. The figure (contact force and altitude vs time)
goes to DIR/run_and_plot.png; DIR defaults to a new temporary directory.
"""
import argparse
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt

import quadforce


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="directory for the figure (default: a new temp dir)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="quadforce-example-"))
    out.mkdir(parents=True, exist_ok=True)

    # A built-in scenario by name (quadforce.scenarios() lists them); set= overrides keys as
    # the CLI's --set does, e.g. set={"environment.surface.stiffness": 5000}.
    result = quadforce.run("paper-force")
    traj, summary = result.trajectory, result.summary

    # summary.json's keys (docs/outputs.md); times in s, forces in N.
    print("scenario:", result.scenario.name, "-", result.scenario.description)
    print("status:", summary["status"])
    print("first contact at t = {} s".format(summary["contact_time_s"]))
    print("peak contact force: {:.3f} N at t = {:.3f} s".format(
        summary["peak_force_N"], summary["peak_force_time_s"]))
    print("final force (mean over the final window): {:.4f} N (desired {} N)".format(
        summary["final_force_N"], traj["f_desired"][-1]))
    print("force RMS error over the final window: {:.4f} N".format(summary["force_rms_error_N"]))
    print("{} samples, columns: {}".format(len(traj), ", ".join(traj.dtype.names)))

    # Columns by name: t (s), f_contact and f_desired (N, compressive positive), z and z_ref
    # (m, world z up), z_cmd (m: the reference the altitude loop tracks, z_ref + z_c).
    t = traj["t"]
    fig, (ax_f, ax_z) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    ax_f.plot(t, traj["f_contact"], label="f_contact")
    ax_f.plot(t, traj["f_desired"], "--", label="f_desired")
    ax_f.set_ylabel("contact force (N)")
    ax_f.legend()
    ax_z.plot(t, traj["z"], label="z")
    ax_z.plot(t, traj["z_cmd"], "--", label="z_cmd")
    ax_z.axhline(summary["surface_distance_m"], color="k", lw=0.8, label="ceiling")
    ax_z.set_ylim(4.9, 5.05)  # around the ceiling at 5 m (the climb from 0 m is off the plot)
    ax_z.set_ylabel("altitude (m)")
    ax_z.set_xlabel("t (s)")
    ax_z.legend()
    fig.suptitle(result.scenario.name)
    fig.tight_layout()
    path = out / "run_and_plot.png"
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main()
