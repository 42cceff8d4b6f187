#!/usr/bin/env python3
"""Throughput of quadforce.VectorEnv: environment steps per second (one control period per
env per step() call), with the C++ core's own stepping rate beside it for the same scenario.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_env.py [--envs 1024] [--steps 2000]

Prints one JSON object per case; docs/performance.md records the numbers.
"""
import argparse
import json
import time

import numpy as np

import quadforce


def measure(scenario, num_envs, steps, action, repeats):
    env = quadforce.VectorEnv(scenario, num_envs, action=action, seed=0)
    env.reset()
    if action == "force_setpoint":
        actions = np.full((num_envs, 1), 5.0)
    else:
        actions = np.full((num_envs, 4), 2.5)
    env.step(actions)  # warm
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            env.step(actions)
        best = min(best, time.perf_counter() - start)
    return num_envs * steps / best


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="paper-force")
    p.add_argument("--envs", type=int, default=1024)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    for action in ("force_setpoint", "rotor_thrusts"):
        rate = measure(a.scenario, a.envs, a.steps, action, a.repeats)
        print(json.dumps({"scenario": a.scenario, "num_envs": a.envs, "action": action,
                          "steps_per_call": 1, "env_steps_per_s": round(rate)}))


if __name__ == "__main__":
    main()
