"""quadforce.Simulator and quadforce.VectorEnv: stepped episodes give the bits of run(); the
vector environment's shapes, seeds, parameter draws, rewards, termination, truncation and
next-step auto-reset."""
import math

import numpy as np
import pytest

import quadforce

STATE_COLUMNS = ["x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r"]


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def replay_and_compare(set):
    """Steps a Simulator with the commands of run()'s trajectory (paper-force samples every
    control period: row k holds the command applied from t_k on) and compares each state."""
    traj = quadforce.run("paper-force", set=set).trajectory
    sim = quadforce.Simulator("paper-force", set=set)
    for k in range(len(traj) - 1):
        row = traj[k]
        m = sim.measurement
        got = [m.position_W_m[0], m.position_W_m[1], m.position_W_m[2], m.velocity_W_m_s[0],
               m.velocity_W_m_s[1], m.velocity_W_m_s[2], m.roll_rad, m.pitch_rad, m.yaw_rad,
               m.body_rates_B_rad_s[0], m.body_rates_B_rad_s[1], m.body_rates_B_rad_s[2]]
        want = [row[c] for c in STATE_COLUMNS]
        assert np.array_equal(bits(got), bits(want)), "t = {}".format(row["t"])
        assert sim.contact.normal_force_N == row["f_contact"]
        assert sim.contact.penetration_m == row["penetration"]
        running = sim.step([row["F_F"], row["F_B"], row["F_R"], row["F_L"]])
    assert not running and sim.done
    assert sim.time_s == traj["t"][-1]
    assert sim.state.position_W_m[2] == traj["z"][-1]
    return sim, traj


def test_simulator_replaying_a_runs_commands_gives_its_trajectory_bit_for_bit():
    sim, traj = replay_and_compare({"duration": 12})
    assert traj["f_contact"].max() > 0  # through the contact
    with pytest.raises(ValueError, match="the episode has ended"):
        sim.step([0, 0, 0, 0])
    sim.reset()
    assert sim.time_s == 0.0 and not sim.done


def same_summary(got, want):
    """summary.json's dicts equal in every key but wall_time_s (numbers by their bits)."""
    assert set(got) == set(want)
    for key in want:
        if key == "wall_time_s":
            continue
        g, w = got[key], want[key]
        if isinstance(w, float):
            assert isinstance(g, float) and bits([g])[0] == bits([w])[0], key
        else:
            assert g == w, key


def test_simulator_summary_is_runs_for_the_same_commands_bit_for_bit():
    # Through contact, with a control period of 5 physics steps (the end on a control tick).
    set = {"duration": 12, "control_dt": 0.005, "output.dt": 0.005}
    r = quadforce.run("paper-force", set=set)
    sim = quadforce.Simulator("paper-force", set=set)
    assert sim.summary is None  # it runs
    for row in r.trajectory[:-1]:
        sim.step([row["F_F"], row["F_B"], row["F_R"], row["F_L"]])
    assert sim.done and r.summary["contact_time_s"] is not None
    same_summary(sim.summary, r.summary)
    assert sim.summary["wall_time_s"] > 0.0
    sim.reset()
    assert sim.summary is None


def test_simulator_divergence_carries_its_summary():
    sim = quadforce.Simulator("paper-force")
    with pytest.raises(quadforce.DivergenceError) as e:
        while sim.step([6.0, 0.0, 6.0, 0.0]):
            pass
    assert e.value.summary["status"] == "diverged"
    assert e.value.summary["diverged_time_s"] == e.value.time_s
    assert e.value.summary["diverged_cause"] == e.value.cause


def test_vector_env_reports_each_finished_episodes_summary_in_info():
    r = quadforce.run("paper-force", set={"duration": 11})
    env = quadforce.VectorEnv("paper-force", 5, set={"duration": 11}, action="force_setpoint",
                              seed=3)
    obs, info = env.reset()
    f_d = list(env.observation_names).index("f_desired")
    while True:
        obs, reward, terminated, truncated, info = env.step(obs[:, f_d][:, None])
        if truncated.any():
            break
        assert "summary" not in info
    assert truncated.all()
    for i in range(5):
        same_summary(info["summary"][i], r.summary)
        assert info["summary"][i]["wall_time_s"] is None  # the episodes share their steps


def test_simulator_runs_a_tool_away_from_the_centre_of_gravity():
    # Tool 5 cm ahead and 10 cm above: off-centre pressing pitches the vehicle.
    sim, traj = replay_and_compare({"duration": 12, "vehicle.tool_offset": [0.05, 0, 0.1]})
    assert traj["f_contact"].max() > 0 and np.abs(traj["pitch"]).max() > 0
    with pytest.raises(quadforce.ScenarioError, match="vehicle.tool_offset"):
        quadforce.VectorEnv("paper-force", 2, set={"vehicle.tool_offset": [0.05, 0, 0.1]})


def test_simulator_divergence_raises_with_time_and_cause():
    sim = quadforce.Simulator("paper-force")
    with pytest.raises(quadforce.DivergenceError) as e:
        while sim.step([6.0, 0.0, 6.0, 0.0]):  # front and right only: it flips
            pass
    assert "exceeds envelope" in e.value.cause
    assert e.value.time_s == sim.time_s > 0
    assert str(e.value).startswith("simulation diverged at t = ")


def test_vector_env_force_setpoints_of_the_schedule_give_the_built_in_run():
    r = quadforce.run("paper-force", set={"duration": 11})
    env = quadforce.VectorEnv("paper-force", 5, set={"duration": 11}, action="force_setpoint",
                              seed=3)
    obs, info = env.reset()
    names = list(env.observation_names)
    columns = [c for c in names if c not in ("F_F", "F_B", "F_R", "F_L")]
    idx = [names.index(c) for c in columns]
    for k in range(len(r.trajectory) - 1):
        want = np.array([r.trajectory[c][k] for c in columns])
        for i in range(5):
            assert np.array_equal(bits(obs[i, idx]), bits(want)), "env {} t = {}".format(i, k)
        f_d = obs[:, names.index("f_desired")][:, None]
        obs, reward, terminated, truncated, info = env.step(f_d)
    assert truncated.all() and not terminated.any()
    assert obs[0, names.index("t")] == 11.0


def test_vector_env_shapes_names_and_spaces():
    env = quadforce.VectorEnv("paper-force", 6, action="rotor_thrusts", seed=0,
                              set={"vehicle.rotor.thrust_min": 0, "vehicle.rotor.thrust_max": 8})
    obs, info = env.reset()
    assert obs.shape == (6, len(env.observation_names)) == env.observation_space.shape
    assert env.single_observation_space.shape == (len(env.observation_names),)
    assert env.observation_names[:4] == ("t", "x", "y", "z")
    assert env.action_names == ("F_F", "F_B", "F_R", "F_L")
    assert env.single_action_space.shape == (4,) and env.action_space.shape == (6, 4)
    assert list(env.action_low) == [0.0] * 4 and list(env.action_high) == [8.0] * 4
    obs, reward, terminated, truncated, info = env.step(np.full((6, 4), 2.0))
    assert reward.shape == terminated.shape == truncated.shape == info["reset"].shape == (6,)
    assert terminated.dtype == bool
    with pytest.raises(ValueError, match=r"shape \(6, 4\)"):
        env.step(np.zeros((6, 1)))
    fs = quadforce.VectorEnv("paper-force", 3, action="force_setpoint", seed=0)
    assert fs.action_names == ("f_desired",) and fs.single_action_space.shape == (1,)
    fs.reset()
    fs.step(np.full(3, 5.0))  # (num_envs,) is accepted for one value per env
    with pytest.raises(ValueError, match="rotor_thrusts' or 'force_setpoint'"):
        quadforce.VectorEnv("paper-force", 2, action="torques")


def test_vector_env_default_reward_is_the_documented_formula():
    env = quadforce.VectorEnv("paper-force", 4, action="rotor_thrusts", seed=0,
                              set={"vehicle.rotor.thrust_max": 3})
    env.reset()
    names = list(env.observation_names)
    a = np.array([[2.5, 2.5, 2.5, 2.5], [2.6, 2.4, 2.5, 2.5], [4, 4, 4, 4], [2.5, 2.5, 2.4, 2.6]])
    for _ in range(200):
        obs, reward, *_ = env.step(a)
    f, fd = obs[:, names.index("f_contact")], obs[:, names.index("f_desired")]
    roll, pitch = obs[:, names.index("roll")], obs[:, names.index("pitch")]
    tilt = np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1, 1))
    saturated = np.array([0, 0, 1, 0])  # 4 N > thrust_max
    want = -np.abs(f - fd) / np.maximum(np.abs(fd), 1.0) - tilt - 0.1 * saturated
    assert np.allclose(reward, want, rtol=0, atol=1e-12)
    custom = quadforce.VectorEnv("paper-force", 4, seed=0,
                                 reward=lambda obs, act, info: -obs[:, names.index("z")])
    custom.reset()
    obs, reward, *_ = custom.step(a)
    assert np.array_equal(reward, -obs[:, names.index("z")])


def test_vector_env_seeds_reproduce_and_parameters_stay_within_their_specs():
    params = ["vehicle.mass=uniform:0.9:1.1", "environment.surface.stiffness=loguniform:100:100000",
              "environment.surface.distance=4.9,5.0"]
    short = {"duration": 0.005}  # five control periods: episodes restart often
    a = quadforce.VectorEnv("paper-force", 64, set=short, action="force_setpoint", seed=7, params=params)
    b = quadforce.VectorEnv("paper-force", 64, set=short, action="force_setpoint", seed=7, params=params)
    c = quadforce.VectorEnv("paper-force", 64, set=short, action="force_setpoint", seed=8, params=params)
    drawn = {"vehicle.mass": [], "environment.surface.stiffness": []}
    oa, ia = a.reset()
    ob, ib = b.reset()
    oc, ic = c.reset()
    assert np.array_equal(oa, ob)
    assert not np.array_equal(ia["parameters"]["vehicle.mass"], ic["parameters"]["vehicle.mass"])
    f = np.full((64, 1), 5.0)
    for _ in range(40):
        ra = a.step(f)
        rb = b.step(f)
        for x, y in zip(ra[:4], rb[:4]):
            assert np.array_equal(x, y)
        for key in drawn:
            drawn[key].extend(ra[4]["parameters"][key])
        assert np.array_equal(ra[4]["parameters"]["environment.surface.distance"],
                              np.tile([4.9, 5.0], 32))
    mass = np.array(drawn["vehicle.mass"])
    k = np.array(drawn["environment.surface.stiffness"])
    assert mass.min() >= 0.9 and mass.max() < 1.1
    assert k.min() >= 100 and k.max() < 100000
    assert len(np.unique(mass)) > 64  # redrawn at the auto-resets
    # ln k is uniform over [ln 100, ln 1e5): its mean within 5 standard errors.
    n_draws = len(np.unique(k))
    sd = (math.log(1e5) - math.log(100)) / math.sqrt(12 * n_draws)
    assert abs(np.log(np.unique(k)).mean() - 0.5 * (math.log(100) + math.log(1e5))) < 5 * sd
    # reset(seed=s) starts the streams again; VectorEnv(seed=s).reset() draws the same.
    o1, i1 = a.reset(seed=11)
    d = quadforce.VectorEnv("paper-force", 64, set=short, action="force_setpoint", seed=11, params=params)
    o2, i2 = d.reset()
    assert np.array_equal(i1["parameters"]["vehicle.mass"], i2["parameters"]["vehicle.mass"])
    assert np.array_equal(o1, o2)


def test_vector_env_truncates_at_the_duration_and_auto_resets_on_the_next_step():
    env = quadforce.VectorEnv("paper-force", 3, set={"duration": 0.003}, action="force_setpoint",
                              seed=0)
    obs, _ = env.reset()
    first = obs.copy()
    t = list(env.observation_names).index("t")
    f = np.full((3, 1), 5.0)
    for k in range(1, 4):
        obs, reward, terminated, truncated, info = env.step(f)
        assert obs[0, t] == pytest.approx(0.001 * k)
        assert truncated.all() == (k == 3) and not terminated.any()
    obs, reward, terminated, truncated, info = env.step(f)  # the auto-reset step
    assert info["reset"].all() and not truncated.any() and not terminated.any()
    assert np.array_equal(reward, np.zeros(3)) and np.array_equal(obs, first)
    obs, *_ = env.step(f)
    assert obs[0, t] == 0.001


def test_vector_env_terminates_a_diverging_env_alone_with_its_cause():
    env = quadforce.VectorEnv("paper-force", 2, action="rotor_thrusts", seed=0)
    env.reset()
    a = np.array([[6.0, 0.0, 6.0, 0.0], [2.45, 2.45, 2.45, 2.45]])
    for _ in range(5000):
        obs, reward, terminated, truncated, info = env.step(a)
        if terminated.any():
            break
    assert terminated[0] and not terminated[1] and not truncated.any()
    assert "exceeds envelope" in info["divergence"][0] and info["divergence"][1] == ""
    obs, reward, terminated, truncated, info = env.step(a)
    assert info["reset"][0] and not info["reset"][1]
    assert obs[0, list(env.observation_names).index("t")] == 0.0
    nan = np.array([[math.nan, 1, 1, 1], [2.45, 2.45, 2.45, 2.45]])
    obs, reward, terminated, truncated, info = env.step(nan)
    assert terminated[0] and info["divergence"][0] == "the action holds a non-finite rotor thrust"


def test_vector_env_bad_specs_and_bad_draws_raise_scenario_errors():
    with pytest.raises(quadforce.ScenarioError, match="loguniform:lo:hi needs lo > 0"):
        quadforce.VectorEnv("paper-force", 2, params=["environment.surface.stiffness=loguniform:0:10"])
    with pytest.raises(quadforce.ScenarioError, match=r"env \d+ \(vehicle.mass=-"):
        quadforce.VectorEnv("paper-force", 64, params=["vehicle.mass=normal:0:1"], seed=1)
    with pytest.raises(quadforce.ScenarioError, match="control_dt"):
        quadforce.VectorEnv("paper-force", 2, set={"control_dt": 0.0015})


HELD_COLUMNS = ["F_F", "F_B", "F_R", "F_L", "z_c", "z_cmd", "u_T", "u_phi", "u_theta", "u_psi",
                "force_control_engaged"]


def csv_rows(path):
    """trajectory.csv's header and rows, as the text's fields."""
    lines = path.read_text().splitlines()
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


def opens_with_view_and_plot(cli_path, run_dir, tmp_path):
    """`quadforce view` and `quadforce plot` read the run directory and write their files."""
    import subprocess

    page = tmp_path / "recorded-view.html"
    v = subprocess.run([cli_path, "view", str(run_dir), "--out", str(page)], capture_output=True,
                       text=True)
    assert v.returncode == 0, v.stderr
    assert page.stat().st_size > 10000
    p = subprocess.run([cli_path, "plot", str(run_dir)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert any(f.suffix in (".png", ".pdf", ".svg") for f in run_dir.iterdir()), p.stdout


def test_a_recorded_vector_env_episode_is_the_clis_run_and_opens_with_view_and_plot(
        cli_path, tmp_path):
    # Env 2 of 5 (lane 2 of the first group) given the schedule's f_d: its recording is the
    # CLI's run directory for the same scenario, but for the command held at the last tick.
    import subprocess

    # A sample at every control update: the last row's held command is the row before's.
    set = {"duration": 11, "control_dt": 0.005, "output.dt": 0.005}
    cli_dir = tmp_path / "cli"
    r = subprocess.run([cli_path, "run", "paper-force", "--set", "duration=11", "--set",
                        "control_dt=0.005", "--set", "output.dt=0.005", "--out", str(cli_dir)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    env = quadforce.VectorEnv("paper-force", 5, set=set, action="force_setpoint", seed=1,
                              record=tmp_path / "rec", record_env=2)
    obs, info = env.reset()
    f_d = list(env.observation_names).index("f_desired")
    truncated = np.zeros(5, dtype=bool)
    while not truncated.all():
        obs, reward, terminated, truncated, info = env.step(obs[:, f_d][:, None])
    assert env.recorded == [str(tmp_path / "rec" / "episode-000000")]
    run_dir = tmp_path / "rec" / "episode-000000"
    assert {"scenario.yaml", "summary.json", "trajectory.csv"} <= {f.name for f in run_dir.iterdir()}
    header, got = csv_rows(run_dir / "trajectory.csv")
    cli_header, want = csv_rows(cli_dir / "trajectory.csv")
    assert header == cli_header and len(got) == len(want) == 2201
    assert got[:-1] == want[:-1]  # every row but the last, character for character
    for c, name in enumerate(header):
        expected = got[-2][c] if name in HELD_COLUMNS else want[-1][c]
        assert got[-1][c] == expected, name
    assert (run_dir / "scenario.yaml").read_text() == (cli_dir / "scenario.yaml").read_text()
    import json

    rec_summary = json.loads((run_dir / "summary.json").read_text())
    cli_summary = json.loads((cli_dir / "summary.json").read_text())
    assert rec_summary["wall_time_s"] is None
    del rec_summary["wall_time_s"], cli_summary["wall_time_s"]
    assert rec_summary == cli_summary
    opens_with_view_and_plot(cli_path, run_dir, tmp_path)
    # The next episode of env 2 (auto-reset) goes into the next directory.
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(obs[:, f_d][:, None])
    assert len(env.recorded) == 1


def test_a_recorded_simulator_episode_holds_the_replayed_run_and_a_reset_one_is_not_written(
        cli_path, tmp_path):
    set = {"duration": 12, "control_dt": 0.005, "output.dt": 0.005}
    traj = quadforce.run("paper-force", set=set).trajectory
    sim = quadforce.Simulator("paper-force", set=set, record=str(tmp_path / "rec"))
    for k in range(100):  # a start, abandoned by the reset: not written
        sim.step([traj[k]["F_F"], traj[k]["F_B"], traj[k]["F_R"], traj[k]["F_L"]])
    sim.reset()
    for row in traj[:-1]:
        sim.step([row["F_F"], row["F_B"], row["F_R"], row["F_L"]])
    assert sim.done and sim.recorded == [str(tmp_path / "rec" / "episode-000000")]
    run_dir = tmp_path / "rec" / "episode-000000"
    header, rows = csv_rows(run_dir / "trajectory.csv")
    assert len(rows) == len(traj)
    recorded = np.array([[float(v) for v in row] for row in rows])
    for name in STATE_COLUMNS + ["t", "f_contact", "penetration", "f_desired", "z_ref"]:
        c = header.index(name)
        assert np.array_equal(bits(recorded[:, c]), bits(traj[name])), name
    # The commands it was given, and a controller without logged signals: z_cmd is z_ref.
    for name in ["F_F", "F_B", "F_R", "F_L"]:
        c = header.index(name)
        assert np.array_equal(bits(recorded[:-1, c]), bits(traj[name][:-1])), name
    assert np.array_equal(recorded[:, header.index("z_cmd")], traj["z_ref"])
    import json

    written = json.loads((run_dir / "summary.json").read_text())
    assert written == sim.summary
    opens_with_view_and_plot(cli_path, run_dir, tmp_path)


def test_record_refuses_a_path_that_is_not_one_and_a_directory_it_cannot_write(tmp_path):
    with pytest.raises(TypeError, match="record: expected None or a directory path"):
        quadforce.Simulator("paper-force", record=3)
    with pytest.raises(ValueError, match=r"record_env: expected an int in \[0, 3\], got 4"):
        quadforce.VectorEnv("paper-force", 4, record=str(tmp_path), record_env=4)
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    with pytest.raises(OSError, match="exists and is not a directory"):
        quadforce.Simulator("paper-force", record=str(blocker))
