"""A vector environment: many episodes stepped together in C++, Gymnasium's vector API.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/vector_env.py [--out DIR] [--steps N]

NUM_ENVS episodes of paper-force, each on a ceiling whose stiffness is drawn log-uniformly
between 100 and 100,000 N/m (the sweep's SPEC form, docs/sweeps.md), with
action="force_setpoint": the action is the desired contact force f_d (N) that the paper's
controller regulates. The policy here is fixed (f_d = 5 N everywhere); an agent would choose
it from the observations. Episodes are shortened to EPISODE_S so that some of them end during
the loop and auto-reset: on the step after an episode ends (terminated or truncated), that
episode starts again with a new stiffness, its action is ignored, and info["reset"] marks it.

Writes DIR/vector_env.csv: per step, the mean reward and the counts of ended episodes.
"""
import argparse
import tempfile
from pathlib import Path

import numpy as np

import quadforce

NUM_ENVS = 64
EPISODE_S = 12.0  # s: long enough to reach the ceiling (the reference steps up at 10 s)
F_D_N = 5.0       # N: the fixed policy's desired force


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="directory for the outputs (default: a new temp dir)")
    parser.add_argument("--steps", type=int, default=15000,
                        help="control periods to step (default 15000: 15 s at 1 ms)")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="quadforce-example-"))
    out.mkdir(parents=True, exist_ok=True)

    env = quadforce.VectorEnv(
        "paper-force", NUM_ENVS, set={"duration": EPISODE_S}, action="force_setpoint",
        params={"environment.surface.stiffness": "loguniform:100:100000"}, seed=1)
    print("observations:", ", ".join(env.observation_names))
    print("actions:", env.action_names, "low", env.action_low, "high", env.action_high)
    print("one control period per step: {} s".format(env.control_dt_s))

    obs, info = env.reset(seed=1)          # the same seed gives the same stiffness draws
    k = info["parameters"]["environment.surface.stiffness"]
    print("stiffness drawn (N/m): min {:.0f}, median {:.0f}, max {:.0f}".format(
        k.min(), np.median(k), k.max()))

    actions = np.full((NUM_ENVS, 1), F_D_N)  # shape (num_envs, 1): f_d for every episode
    i_f = env.observation_names.index("f_contact")
    rows = []
    for step in range(args.steps):
        obs, reward, terminated, truncated, info = env.step(actions)
        rows.append((step, reward.mean(), terminated.sum(), truncated.sum(), info["reset"].sum()))
        if terminated.any():   # left the envelope: info["divergence"] says why, per episode
            for i in np.flatnonzero(terminated):
                print("step {}: env {} terminated: {}".format(step, i, info["divergence"][i]))
        if truncated.any():
            print("step {}: {} episodes reached {} s (truncated); mean contact force {:.3f} N; "
                  "they restart on the next step".format(
                      step, truncated.sum(), EPISODE_S, obs[truncated, i_f].mean()))
        if info["reset"].any():
            print("step {}: {} episodes auto-reset (reward 0, action ignored)".format(
                step, info["reset"].sum()))

    rewards = np.array([r[1] for r in rows])
    print("mean reward per step over {} steps: {:.4f}".format(args.steps, rewards.mean()))
    path = out / "vector_env.csv"
    np.savetxt(path, np.array(rows), delimiter=",", fmt=["%d", "%.9g", "%d", "%d", "%d"],
               header="step,mean_reward,terminated,truncated,reset", comments="")
    print("wrote", path)
    env.close()


if __name__ == "__main__":
    main()
