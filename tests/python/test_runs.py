"""quadforce.run() gives the CLI's results bit for bit; set= is --set; divergence."""
import numpy as np
import pytest

import quadforce
from conftest import bits, without_wall_time


def test_scenarios_are_the_cli_list(cli_path):
    import subprocess
    listed = subprocess.run([cli_path, "list"], capture_output=True, text=True, check=True).stdout
    assert quadforce.scenarios() == [line.split()[0] for line in listed.splitlines()]


@pytest.mark.parametrize("name", ["paper-force", "paper-altitude"])
def test_run_equals_cli_bit_for_bit(name, cli_run):
    cli = cli_run(name)
    assert cli.returncode == 0, cli.stderr
    expected = cli.trajectory()
    r = quadforce.run(name)
    assert r.trajectory.dtype.names == expected.dtype.names
    assert len(r.trajectory.dtype.names) == 32
    # One row per output sample, t = 0 to duration inclusive.
    assert len(r.trajectory) == round(r.scenario.duration_s / r.scenario.output_dt_s) + 1
    assert np.array_equal(bits(r.trajectory), bits(expected))
    assert list(r.summary) == list(cli.summary())  # the same keys in the same order
    assert without_wall_time(r.summary) == without_wall_time(cli.summary())
    assert r.summary["wall_time_s"] > 0
    assert r.scenario.to_yaml() == cli.scenario_yaml()


def test_trajectory_is_handed_over_without_a_copy():
    r = quadforce.run("paper-altitude", set={"duration": 0.1})
    assert not r.trajectory.flags.owndata  # its buffer is the C++ vector, kept by a capsule
    assert type(r.trajectory.base).__name__ == "PyCapsule"
    assert r.trajectory.flags.c_contiguous and r.trajectory.flags.writeable


def test_set_is_the_clis_set(cli_run):
    overrides = {"vehicle.mass": 1.2, "vehicle.inertia": [0.02, 0.02, 0.04],
                 "references.z.initial": 3, "duration": 5.0}
    cli = cli_run("paper-altitude", "--set", "vehicle.mass=1.2",
                  "--set", "vehicle.inertia=[0.02, 0.02, 0.04]",
                  "--set", "references.z.initial=3", "--set", "duration=5.0")
    assert cli.returncode == 0, cli.stderr
    r = quadforce.run("paper-altitude", set=overrides)
    assert np.array_equal(bits(r.trajectory), bits(cli.trajectory()))
    assert without_wall_time(r.summary) == without_wall_time(cli.summary())
    # The same through load(), and through a loaded Scenario with more overrides.
    s = quadforce.load("paper-altitude", set=overrides)
    assert s.to_yaml() == cli.scenario_yaml()
    assert s.duration_s == 5.0
    again = quadforce.load(quadforce.load("paper-altitude", set={"vehicle.mass": 1.2}),
                           set={k: v for k, v in overrides.items() if k != "vehicle.mass"})
    assert again.to_yaml() == s.to_yaml()


def test_set_values_become_yaml_texts():
    # bools true/false, tuples as flow lists, numpy numbers as numbers, strings as given
    s = quadforce.load("paper-force", set={"initial.position": (0, 0, np.float64(0.5)),
                                           "force_control.mode": "force",
                                           "controller.derivative": "measurement"})
    text = s.to_yaml()
    assert "position: [0, 0, 0.5]" in text and "mode: force" in text
    with pytest.raises(TypeError, match="set"):
        quadforce.load("paper-force", set=["vehicle.mass=1.2"])
    with pytest.raises(TypeError, match=r"set\['vehicle.mass'\]"):
        quadforce.load("paper-force", set={"vehicle.mass": object()})
    # None is null (no bound), a dict a flow map; an infinity is YAML's .inf, which the
    # reader knows as a number (and refuses as the CLI does).
    bounded = quadforce.load("paper-force", set={"vehicle.rotor": {"thrust_max": 10.0}})
    assert "thrust_max: 10" in bounded.to_yaml()
    unbounded = quadforce.load(bounded, set={"vehicle.rotor.thrust_max": None})
    assert unbounded.to_yaml() == quadforce.load("paper-force").to_yaml()
    with pytest.raises(quadforce.ScenarioError, match=r"thrust_max=\.inf: .*got \.inf"):
        quadforce.load("paper-force", set={"vehicle.rotor.thrust_max": float("inf")})


def test_scenario_properties():
    s = quadforce.load("paper-force")
    assert (s.name, s.duration_s, s.physics_dt_s, s.control_dt_s) == ("paper-force", 60.0, 0.001, 0.001)
    assert s.description and s.controller_kind == "paper"
    assert quadforce.load(s) is s
    # Pickled (multiprocessing, copy) as its resolved text: the same scenario back.
    import copy
    import pickle
    back = pickle.loads(pickle.dumps(quadforce.load("paper-force", set={"vehicle.mass": 1.1})))
    assert back == quadforce.load("paper-force", set={"vehicle.mass": 1.1}) and back != s
    assert copy.deepcopy(s) == s and back.name == "paper-force"


def test_divergence_raises_with_the_partial_run(cli_run):
    # paper-altitude climbs from the ground to 4.98 m: its speed passes 1 m/s within 11 ms.
    # The envelope is tested after every physics step, and every step is a sample here, so
    # the run stops at the first sample beyond the bound and holds every one before it.
    max_speed = 1.0
    cli = cli_run("paper-altitude", "--set", "envelope.max_speed=1")
    assert cli.returncode == 3
    with pytest.raises(quadforce.DivergenceError) as info:
        quadforce.run("paper-altitude", set={"envelope.max_speed": max_speed})
    e = info.value
    assert isinstance(e, RuntimeError)
    assert str(e) + " (the files above hold the run up to then)" == cli.error
    assert 0 < e.time_s < 1.0
    assert "max_speed" in e.cause and str(e).endswith(e.cause)
    t = e.trajectory
    assert len(t) > 0 and t["t"][-1] < e.time_s
    assert all(np.isfinite(t[name]).all() for name in ["t", "x", "y", "z", "vx", "vy", "vz", "F_F"])
    speed = np.sqrt(t["vx"] ** 2 + t["vy"] ** 2 + t["vz"] ** 2)
    assert speed.max() <= max_speed
    assert np.array_equal(bits(t), bits(cli.trajectory()))
    assert e.summary["status"] == "diverged" and e.summary["diverged_time_s"] == e.time_s
    assert without_wall_time(e.summary) == without_wall_time(cli.summary())
    assert e.scenario.name == "paper-altitude"


def test_a_run_without_python_controller_releases_the_gil():
    # 3 M physics steps (about 0.3 s) with a sample every 10 s. While it runs in a thread, this
    # thread keeps running Python: its longest pause between two iterations stays far below
    # the run's time. With the GIL held by the run, that pause would be the whole run.
    import threading
    import time
    overrides = {"duration": 3000.0, "output.dt": 10.0}
    start = time.perf_counter()
    quadforce.run("paper-force", set=overrides)
    alone_s = time.perf_counter() - start
    worker = threading.Thread(target=quadforce.run, args=("paper-force",), kwargs={"set": overrides})
    longest_s, last = 0.0, time.perf_counter()
    worker.start()
    while worker.is_alive():
        now = time.perf_counter()
        longest_s, last = max(longest_s, now - last), now
    worker.join()
    assert longest_s < 0.5 * alone_s, (longest_s, alone_s)
