"""examples/python's scripts run as a user runs them (/usr/bin/python3, PYTHONPATH from the
environment, --out a fresh directory), exit 0 and write what their docstrings say."""
import csv
import os
import subprocess
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "python"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run_example(name, out, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run(["/usr/bin/python3", str(EXAMPLES / name), "--out", str(out), *args],
                       capture_output=True, text=True, timeout=120, env=env)
    assert p.returncode == 0, "{} exited {}:\n{}\n{}".format(name, p.returncode, p.stdout, p.stderr)
    return p.stdout


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def assert_png(path):
    assert path.is_file(), path
    with open(path, "rb") as f:
        assert f.read(8) == PNG_SIGNATURE, "{} is not a PNG".format(path)


def test_run_and_plot(tmp_path):
    stdout = run_example("run_and_plot.py", tmp_path)
    assert_png(tmp_path / "run_and_plot.png")
    assert "status: ok" in stdout


def test_custom_controller(tmp_path):
    stdout = run_example("custom_controller.py", tmp_path)
    assert_png(tmp_path / "custom_controller.png")
    assert stdout.count("status ok") == 2, stdout
    rows = read_csv(tmp_path / "simulator_hover.csv")
    # 4 s at control_dt 1 ms: the initial state and one row per control period.
    assert len(rows) == 4001
    assert float(rows[0]["t"]) == 0.0 and float(rows[0]["z"]) == 0.0
    # The hover PD (omega_n = 2 rad/s, damping ratio 0.75) climbs 1 m; after 4 s the error's
    # envelope is 1 m * exp(-0.75 * 2 * 4) / sqrt(1 - 0.75^2) = 3.7 mm: within 5 mm of 1 m.
    assert abs(float(rows[-1]["t"]) - 4.0) < 1e-9
    assert abs(float(rows[-1]["z"]) - 1.0) < 5e-3


def test_vector_env(tmp_path):
    stdout = run_example("vector_env.py", tmp_path, "--steps", "12002")
    rows = read_csv(tmp_path / "vector_env.csv")
    assert len(rows) == 12002
    # Every episode lasts 12 s = 12,000 control periods: all 64 are truncated at step 11999
    # (none diverges on the way), and the next step resets them (next-step auto-reset).
    ends = [(int(r["step"]), int(r["truncated"]), int(r["reset"]))
            for r in rows if int(r["truncated"]) or int(r["reset"])]
    assert ends == [(11999, 64, 0), (12000, 0, 64)], ends
    assert all(int(r["terminated"]) == 0 for r in rows)
    assert float(rows[12000]["mean_reward"]) == 0.0   # a reset step's reward
    assert "mean reward per step" in stdout
