"""Python controllers in the loop: wrap the paper's controller, and step a simulator yourself.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/custom_controller.py [--out DIR]

Part 1: quadforce.run(scenario, controller=...) calls a Python controller once per control
period. RampedForce wraps quadforce.PaperController and changes one thing: from first contact
it ramps the desired force f_d from 0 N up to the scenario's schedule over RAMP_S seconds,
instead of asking for the whole 5 N at once. It returns the paper controller's ControlOutput,
so the trajectory logs z_c, z_cmd, U and force_control_engaged as a built-in run does.

Part 2: quadforce.Simulator steps one episode a control period at a time; here a hover PD
controller (altitude and attitude, rotor thrusts by the inverse of the rotor matrix of
docs/conventions.md) climbs from the ground to Z_HOVER_M.

Writes DIR/custom_controller.png (contact force, paper controller vs the ramped one) and
DIR/simulator_hover.csv (t, z, vz of the Simulator loop); DIR defaults to a new temp dir.
"""
import argparse
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import quadforce

RAMP_S = 2.0  # s: how long the desired force takes to rise from 0 N to the schedule's value


class RampedForce:
    """The paper's controller with f_d ramped in from first contact (a Python controller:
    update(t_s, measurement, references) -> ControlOutput; reset() before each run)."""

    def __init__(self, scenario):
        self.paper = quadforce.PaperController(scenario)
        self.contact_time_s = None

    def reset(self):
        self.paper.reset()
        self.contact_time_s = None

    def update(self, t_s, measurement, references):
        if self.contact_time_s is None and measurement.f_contact_N > 0.0:
            self.contact_time_s = t_s
        share = 0.0
        if self.contact_time_s is not None:
            share = min((t_s - self.contact_time_s) / RAMP_S, 1.0)
        # References are read-only: make new ones with f_d scaled, the rest as scheduled.
        ramped = quadforce.References(z_m=references.z_m, roll_rad=references.roll_rad,
                                      pitch_rad=references.pitch_rad, yaw_rad=references.yaw_rad,
                                      force_N=share * references.force_N)
        return self.paper.update(t_s, measurement, ramped)


def wrapped_paper_controller(out):
    # 20 s of paper-force (contact comes soon after the 10 s reference step) keeps it quick:
    # the Python controller runs once per control period, 20,000 times here.
    scenario = quadforce.load("paper-force", set={"duration": 20.0})
    builtin = quadforce.run(scenario)                     # the C++ paper controller
    ramped = quadforce.run(scenario, controller=RampedForce(scenario))
    for label, r in (("paper controller", builtin), ("ramped f_d", ramped)):
        s = r.summary
        print("{:17s} peak force {:.3f} N at {:.3f} s, final force {:.4f} N, status {}".format(
            label, s["peak_force_N"], s["peak_force_time_s"], s["final_force_N"], s["status"]))

    fig, ax = plt.subplots(figsize=(8, 4))
    for label, r in (("paper controller", builtin), ("ramped f_d (Python)", ramped)):
        ax.plot(r.trajectory["t"], r.trajectory["f_contact"], label=label)
    ax.plot(ramped.trajectory["t"], ramped.trajectory["f_desired"], "k--", lw=0.8,
            label="f_desired (schedule)")
    ax.set_xlim(9.5, 20.0)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("contact force (N)")
    ax.legend()
    fig.tight_layout()
    path = out / "custom_controller.png"
    fig.savefig(path, dpi=100)
    print("wrote", path)


# Part 2: the vehicle's mass and gravity, set explicitly so that the controller below knows them.
MASS_KG = 1.0
GRAVITY_M_S2 = 9.81
Z_HOVER_M = 1.0           # m: hover height, well below paper-altitude's ceiling at 5 m
KP_Z, KD_Z = 4.0, 3.0     # 1/s^2, 1/s: altitude PD (omega_n = 2 rad/s, damping ratio 0.75)
KP_ATT, KD_ATT = 0.5, 0.1  # N m/rad, N m s/rad: attitude PD (holds level)
ARM_LENGTH_M = 0.25       # m: centre of gravity to each rotor


def hover_thrusts(m, arm_length_m):
    """Rotor thrusts (F_F, F_B, F_R, F_L) in N for a level hover at Z_HOVER_M."""
    z, vz = m.position_W_m[2], m.velocity_W_m_s[2]
    p, q, _ = m.body_rates_B_rad_s
    # Total thrust u_T: gravity plus the PD's acceleration, divided by the tilt's cosine.
    u_T = MASS_KG * (GRAVITY_M_S2 + KP_Z * (Z_HOVER_M - z) - KD_Z * vz) / m.cos_roll_cos_pitch
    u_phi = -KP_ATT * m.roll_rad - KD_ATT * p      # about x_B
    u_theta = -KP_ATT * m.pitch_rad - KD_ATT * q   # about y_B
    # Inverse of u_T = sum F, u_phi = l (F_L - F_R), u_theta = l (F_B - F_F) (no yaw torque).
    half = 0.5 / arm_length_m
    return [u_T / 4 - half * u_theta, u_T / 4 + half * u_theta,
            u_T / 4 - half * u_phi, u_T / 4 + half * u_phi]


def simulator_hover(out):
    sim = quadforce.Simulator("paper-altitude", set={
        "duration": 4.0, "vehicle.mass": MASS_KG, "gravity": GRAVITY_M_S2,
        "vehicle.arm_length": ARM_LENGTH_M})
    sim.reset()
    rows = [(sim.time_s, sim.state.position_W_m[2], sim.state.velocity_W_m_s[2])]
    # step() holds the thrusts for one control period and returns False at the duration.
    while sim.step(hover_thrusts(sim.measurement, ARM_LENGTH_M)):
        rows.append((sim.time_s, sim.state.position_W_m[2], sim.state.velocity_W_m_s[2]))
    rows.append((sim.time_s, sim.state.position_W_m[2], sim.state.velocity_W_m_s[2]))
    print("Simulator: {} control periods, z = {:.4f} m at t = {:.3f} s (target {} m)".format(
        len(rows) - 1, rows[-1][1], rows[-1][0], Z_HOVER_M))
    path = out / "simulator_hover.csv"
    np.savetxt(path, np.array(rows), delimiter=",", fmt="%.9g", header="t,z,vz", comments="")
    print("wrote", path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="directory for the outputs (default: a new temp dir)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="quadforce-example-"))
    out.mkdir(parents=True, exist_ok=True)
    wrapped_paper_controller(out)
    simulator_hover(out)


if __name__ == "__main__":
    main()
