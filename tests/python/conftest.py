"""Shared fixtures of the Python module's tests: the CLI they compare against.

ctest runs this suite with PYTHONPATH=<build>/python and QUADFORCE_CLI=<the quadforce
executable of the same build> (tests/CMakeLists.txt)."""
import json
import os
import subprocess

import numpy as np
import pytest


@pytest.fixture(scope="session")
def cli_path():
    path = os.environ.get("QUADFORCE_CLI")
    if not path:
        pytest.fail("QUADFORCE_CLI is not set: the path of the quadforce executable of the "
                    "build whose module is tested (ctest sets it)")
    if not os.access(path, os.X_OK):
        pytest.fail("QUADFORCE_CLI={}: not an executable".format(path))
    return path


class CliRun:
    """What `quadforce run ... --trajectory npy` gave: exit status, stderr, the files."""

    def __init__(self, returncode, stderr, out):
        self.returncode = returncode
        self.stderr = stderr
        self.out = out

    @property
    def error(self):
        """The message after "quadforce: error: " (its first error line)."""
        prefix = "quadforce: error: "
        lines = [l for l in self.stderr.splitlines() if l.startswith(prefix)]
        assert lines, "the CLI printed no error: " + self.stderr
        return lines[0][len(prefix):]

    def trajectory(self):
        return np.load(os.path.join(self.out, "trajectory.npy"))

    def summary(self):
        with open(os.path.join(self.out, "summary.json")) as f:
            return json.load(f)

    def scenario_yaml(self):
        with open(os.path.join(self.out, "scenario.yaml")) as f:
            return f.read()


@pytest.fixture
def cli_run(cli_path, tmp_path):
    """cli_run(scenario, *args) runs `quadforce run scenario args --trajectory npy` into a
    fresh directory."""
    count = [0]

    def run(scenario, *args):
        count[0] += 1
        out = str(tmp_path / "run{}".format(count[0]))
        p = subprocess.run([cli_path, "run", scenario, *args, "--trajectory", "npy", "--out", out],
                           capture_output=True, text=True, timeout=120)
        return CliRun(p.returncode, p.stderr, out)

    return run


def bits(trajectory):
    """A structured float64 array's raw bits, one uint64 per value (NaN == NaN, -0 != 0)."""
    assert all(trajectory.dtype[name] == np.float64 for name in trajectory.dtype.names)
    return np.ascontiguousarray(trajectory).view(np.uint64).reshape(len(trajectory), -1)


def without_wall_time(summary):
    assert "wall_time_s" in summary
    return {k: v for k, v in summary.items() if k != "wall_time_s"}
