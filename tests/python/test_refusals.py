"""The module refuses what it cannot mean (issue 25), one test group per kind of input:
numbers (actions, commands, controller returns, field values), non-finite actions, integer
arguments, set= and params= keys, NUL characters in names, and objects made without __init__.
Each refusal is a TypeError or ValueError whose message names the argument, and leaves the
object as it was."""
import datetime
import decimal
import fractions
import itertools
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import quadforce

N = 5  # two lane groups: an env alone in the second one too


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


# -- numbers: one reader for every entry point ---------------------------------------------

# Values that are not 4 real numbers, with the exception they must raise.
NOT_FOUR_REAL_NUMBERS = [
    ("a dict (its iteration gives its keys)", {0: 2.5, 1: 2.5, 2: 2.5, 3: 2.5}, TypeError),
    ("a set (no order)", {2.5, 2.6, 2.7, 2.8}, TypeError),
    ("strings of numbers", ["2.5", "2.5", "2.5", "2.5"], TypeError),
    ("a str", "2.52.52.52.5", TypeError),
    ("bytes", b"\x01\x02\x03\x04", TypeError),
    ("datetimes", [datetime.datetime(2026, 1, 1)] * 4, TypeError),
    ("timedeltas", [datetime.timedelta(seconds=2)] * 4, TypeError),
    ("numpy datetime64", np.array(["2026-01-01"] * 4, dtype="datetime64[D]"), TypeError),
    ("numpy timedelta64 (an 'integer' to numpy)", np.array([2] * 4, dtype="timedelta64[s]"),
     TypeError),
    ("numpy timedelta64 scalars", [np.timedelta64(2, "s")] * 4, TypeError),
    ("complex numbers", [2.5 + 0j] * 4, TypeError),
    ("a complex numpy array (numpy would drop the imaginary part)", np.full(4, 2.5 + 1j),
     TypeError),
    ("numpy complex scalars", [np.complex128(2.5)] * 4, TypeError),
    ("bools", [True, True, True, True], TypeError),
    ("a bool numpy array", np.ones(4, dtype=bool), TypeError),
    ("Decimals (not numbers.Real)", [decimal.Decimal("2.5")] * 4, TypeError),
    ("None", None, TypeError),
    ("one number", 2.5, ValueError),
    ("3 numbers", [2.5, 2.5, 2.5], ValueError),
    ("5 numbers", [2.5] * 5, ValueError),
    ("shape (4, 1)", np.full((4, 1), 2.5), ValueError),
    ("shape (1, 4)", np.full((1, 4), 2.5), ValueError),
    ("shape (2, 2)", [[2.5, 2.5], [2.5, 2.5]], ValueError),
    ("a long iterator", itertools.repeat(2.5, 10 ** 5), ValueError),
]


def free_flight(duration=1.0):
    return quadforce.load("paper-altitude", set={"duration": duration})


@pytest.mark.parametrize("case", NOT_FOUR_REAL_NUMBERS, ids=[c[0] for c in NOT_FOUR_REAL_NUMBERS])
def test_simulator_step_takes_exactly_4_real_numbers(case):
    _, value, error = case
    sim = quadforce.Simulator(free_flight())
    with pytest.raises(error, match=r"^Simulator.step: rotor_thrusts_N.*expected"):
        sim.step(value)
    assert sim.time_s == 0.0 and not sim.done  # nothing happened


@pytest.mark.parametrize("case", NOT_FOUR_REAL_NUMBERS, ids=[c[0] for c in NOT_FOUR_REAL_NUMBERS])
def test_a_controllers_return_is_exactly_4_real_numbers(case):
    _, value, error = case
    with pytest.raises(error, match=r"^controller at t = 0.0 s: return value.*expected"):
        quadforce.run(free_flight(0.01), controller=lambda t, m, r: value)


@pytest.mark.parametrize("case", NOT_FOUR_REAL_NUMBERS, ids=[c[0] for c in NOT_FOUR_REAL_NUMBERS])
def test_control_output_and_measurement_fields_take_exactly_their_real_numbers(case):
    _, value, error = case
    with pytest.raises(error, match=r"^ControlOutput.rotor_thrust_N.*expected"):
        quadforce.ControlOutput(rotor_thrust_N=value)
    o = quadforce.ControlOutput(rotor_thrust_N=[1, 2, 3, 4])
    with pytest.raises(error, match=r"^ControlOutput.rotor_thrust_N.*expected"):
        o.rotor_thrust_N = value
    assert o.rotor_thrust_N.tolist() == [1.0, 2.0, 3.0, 4.0]
    with pytest.raises(error, match=r"^Measurement.quaternion_WB.*expected"):
        quadforce.Measurement(quaternion_WB=value)


NOT_ONE_REAL_NUMBER = [
    ("a str", "2.5"),
    ("a complex", 2.5 + 0j),
    ("a numpy complex", np.complex128(2.5)),
    ("a bool", True),
    ("a numpy bool", np.bool_(True)),
    ("a datetime", datetime.datetime(2026, 1, 1)),
    ("a numpy timedelta64", np.timedelta64(2, "s")),
    ("a Decimal", decimal.Decimal("2.5")),
]


@pytest.mark.parametrize("case", NOT_ONE_REAL_NUMBER, ids=[c[0] for c in NOT_ONE_REAL_NUMBER])
def test_scalar_fields_and_times_take_one_real_number(case):
    _, value = case
    with pytest.raises(TypeError, match=r"^Measurement.t_s: expected a real number"):
        quadforce.Measurement(t_s=value)
    with pytest.raises(TypeError, match=r"^References.force_N: expected a real number"):
        quadforce.References(force_N=value)
    with pytest.raises(TypeError, match=r"^ControlOutput.z_c_m: expected a real number"):
        quadforce.ControlOutput(z_c_m=value)
    paper = quadforce.PaperController(quadforce.load("paper-force"))
    with pytest.raises(TypeError, match=r"^PaperController.update: t_s: expected a real number"):
        paper.update(value, quadforce.Measurement(), quadforce.References())


def test_a_sequence_is_not_one_number():
    with pytest.raises(ValueError, match=r"^Measurement.t_s: expected a real number, got a list"):
        quadforce.Measurement(t_s=[2.5])
    with pytest.raises(ValueError, match=r"^References.z_m: expected a real number, got shape \(1,\)"):
        quadforce.References(z_m=np.array([2.5]))


@pytest.mark.parametrize("action", ["rotor_thrusts", "force_setpoint"])
def test_vector_env_actions_are_real_numbers_of_exactly_its_shape(action):
    env = quadforce.VectorEnv("paper-force", N, action=action, seed=0)
    obs, _ = env.reset()
    width = 4 if action == "rotor_thrusts" else 1
    good = np.full((N, width), 2.45 if width == 4 else 5.0)
    bad = [
        (TypeError, good.astype(complex)),
        (TypeError, good.astype("timedelta64[s]") if width == 1 else good.astype(bool)),
        (TypeError, good.astype(str)),
        (TypeError, [[str(v) for v in row] for row in good]),
        (TypeError, {i: list(row) for i, row in enumerate(good)}),
        (TypeError, [dict(enumerate(row)) for row in good]),
        (ValueError, good[:-1]),                       # one env short
        (ValueError, np.vstack([good, good[:1]])),     # one env too many
        (ValueError, good.reshape(1, N, width)),       # an extra dimension
        (ValueError, good.T if width > 1 else good.reshape(1, N)),
        (ValueError, np.full((N, width + 1), 2.0)),
        (ValueError, [list(row) for row in good[:-1]] + [[2.0] * (width + 1)]),  # ragged
        (ValueError, good[0, 0]),                      # one number is not one per env
        (ValueError, itertools.repeat(list(good[0]), 10 ** 4)),  # long
    ]
    if width == 4:
        bad.append((ValueError, good[:, 0]))  # (num_envs,) is for one value per env
    for error, value in bad:
        with pytest.raises(error, match=r"^VectorEnv.step: actions"):
            env.step(value)
    assert np.array_equal(bits(env._core.observations()), bits(obs))  # no env was stepped


def test_every_form_of_real_numbers_gives_the_same_bits():
    values = [
        [2, 3, 2, 3],
        (2.0, 3.0, 2.0, 3.0),
        np.array([2, 3, 2, 3], dtype=np.int64),
        np.array([2, 3, 2, 3], dtype=np.float32),
        [np.int32(2), np.float64(3), fractions.Fraction(2), np.uint8(3)],
        (x for x in [2.0, 3.0, 2.0, 3.0]),
        np.array([2.0, 3.0, 2.0, 3.0], dtype=object),
        np.array([2.0, 9.0, 3.0, 9.0, 2.0, 9.0, 3.0, 9.0])[::2],  # not contiguous
    ]
    states = []
    for v in values:
        sim = quadforce.Simulator(free_flight())
        sim.step(v)
        states.append(bits(np.concatenate([sim.state.position_W_m, sim.state.velocity_W_m_s,
                                           sim.state.quaternion_WB])))
    for s in states[1:]:
        assert np.array_equal(s, states[0])


def test_an_iterable_is_read_no_further_than_the_expected_count_plus_one():
    pulled = []

    def long():  # endless would do as well, but that hangs the reader of a whole iterable
        for k in range(10 ** 5):
            pulled.append(k)
            yield 2.5

    sim = quadforce.Simulator(free_flight())
    with pytest.raises(ValueError, match=r"expected 4 rotor thrusts .*got more than 4 values"):
        sim.step(long())
    assert len(pulled) == 5
    env = quadforce.VectorEnv("paper-force", N, seed=0)
    env.reset()
    with pytest.raises(ValueError, match=r"^VectorEnv.step: actions: .*got more than 4 values at \[0\]$"):
        env.step([itertools.repeat(2.45) for _ in range(N)])


def test_a_reward_functions_return_is_real_numbers_of_shape_num_envs():
    for value, error in [(np.zeros(N, dtype=complex), TypeError), (["0"] * N, TypeError),
                         (np.zeros((N, 1)), ValueError), (np.zeros(N + 1), ValueError)]:
        env = quadforce.VectorEnv("paper-force", N, seed=0, reward=lambda o, a, i, v=value: v)
        env.reset()
        with pytest.raises(error, match=r"^VectorEnv: the reward function's return"):
            env.step(np.full((N, 4), 2.45))


# -- a non-finite action ends that env's episode, in every action mode ------------------------

@pytest.mark.parametrize("action", ["rotor_thrusts", "force_setpoint"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("k", [1, 4])
def test_a_non_finite_action_terminates_that_env_alone_unstepped(action, bad, k):
    width = 4 if action == "rotor_thrusts" else 1
    good = np.full((N, width), 2.45 if width == 4 else 5.0)
    env = quadforce.VectorEnv("paper-force", N, action=action, seed=0)
    ref = quadforce.VectorEnv("paper-force", N, action=action, seed=0)
    env.reset()
    ref.reset()
    for _ in range(20):  # into the episode: every controller state warm
        env.step(good)
        ref.step(good)
    before = env._core.observations()
    actions = good.copy()
    actions[k, width - 1] = bad
    obs, reward, terminated, truncated, info = env.step(actions)
    ref_obs, *_ = ref.step(good)
    assert terminated[k] and terminated.sum() == 1 and not truncated.any()
    word = "rotor thrust" if width == 4 else "force setpoint f_d"
    assert info["divergence"][k] == "the action holds a non-finite " + word
    assert all(info["divergence"][i] == "" for i in range(N) if i != k)
    assert np.array_equal(bits(obs[k]), bits(before[k]))  # that env was not stepped
    others = [i for i in range(N) if i != k]
    assert np.array_equal(bits(obs[others]), bits(ref_obs[others]))  # the others were
    obs, reward, terminated, truncated, info = env.step(actions)  # the next step resets it
    assert info["reset"][k] and info["reset"].sum() == 1 and reward[k] == 0.0
    assert obs[k, 0] == 0.0 and not terminated.any()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_command_ends_a_simulator_episode(bad):
    sim = quadforce.Simulator(free_flight())
    sim.step([2.5] * 4)
    with pytest.raises(quadforce.DivergenceError, match="non-finite rotor thrust"):
        sim.step([2.5, 2.5, bad, 2.5])
    assert sim.done and sim.time_s == pytest.approx(0.001)


# -- integer arguments: exact ints in range, the argument named -------------------------------

BAD_INTEGERS = [
    ("num_envs", 2.0, TypeError), ("num_envs", 2.5, TypeError), ("num_envs", "2", TypeError),
    ("num_envs", True, TypeError), ("num_envs", np.float64(2), TypeError),
    ("num_envs", None, TypeError), ("num_envs", 0, ValueError), ("num_envs", -1, ValueError),
    ("num_envs", 2 ** 20 + 1, ValueError), ("num_envs", 2 ** 64, ValueError),
    ("seed", 1.0, TypeError), ("seed", 1.5, TypeError), ("seed", "1", TypeError),
    ("seed", False, TypeError), ("seed", np.bool_(True), TypeError), ("seed", -1, ValueError),
    ("seed", 2 ** 64, ValueError),
]


@pytest.mark.parametrize("case", BAD_INTEGERS, ids=["{}={!r}".format(a, v) for a, v, _ in BAD_INTEGERS])
def test_integer_arguments_are_exact_ints_in_range(case):
    argument, value, error = case
    kwargs = {"num_envs": 2, "seed": 0}
    kwargs[argument] = value
    with pytest.raises(error, match=r"^VectorEnv: {}: expected an int".format(argument)):
        quadforce.VectorEnv("paper-force", **kwargs)
    if argument == "seed" and value is not None:
        env = quadforce.VectorEnv("paper-force", 2, seed=3)
        with pytest.raises(error, match=r"^VectorEnv.reset: seed: expected an int"):
            env.reset(seed=value)
        assert env.seed == 3


def test_integer_arguments_take_numpy_integers_and_the_whole_seed_range():
    env = quadforce.VectorEnv("paper-force", np.int64(3), seed=np.uint64(2 ** 64 - 1))
    assert env.num_envs == 3 and type(env.num_envs) is int and env.seed == 2 ** 64 - 1
    obs, _ = env.reset(seed=np.int8(0))
    assert obs.shape == (3, len(env.observation_names)) and env.seed == 0


def test_other_vector_env_arguments_say_what_they_expect():
    with pytest.raises(TypeError, match=r"^VectorEnv: action: expected a str"):
        quadforce.VectorEnv("paper-force", 2, action=1)
    with pytest.raises(TypeError, match=r"^VectorEnv: reward: expected None or a function"):
        quadforce.VectorEnv("paper-force", 2, reward=1.0)
    with pytest.raises(TypeError, match=r"^params: expected a list"):
        quadforce.VectorEnv("paper-force", 2, params="vehicle.mass=1,2")  # not per character
    with pytest.raises(TypeError, match=r"^params\[0\]: expected a str"):
        quadforce.VectorEnv("paper-force", 2, params=[b"vehicle.mass=1,2"])
    env = quadforce.VectorEnv("paper-force", 2, seed=0)
    with pytest.raises(ValueError, match=r"^VectorEnv.reset: options: expected None"):
        env.reset(options={"reset_mask": np.array([True, False])})  # Gymnasium's, not done here


# -- set= and params= keys: no '=' in a key ---------------------------------------------------

def test_a_key_with_an_equals_sign_is_refused_everywhere():
    # "vehicle.mass=2" as a key would be the CLI text vehicle.mass=2=1: vehicle.mass, '2=1'.
    set = {"vehicle.mass=2": 1}
    for call in (lambda: quadforce.load("paper-force", set=set),
                 lambda: quadforce.load(quadforce.load("paper-force"), set=set),
                 lambda: quadforce.run("paper-force", set=set),
                 lambda: quadforce.Simulator("paper-force", set=set),
                 lambda: quadforce.VectorEnv("paper-force", 2, set=set)):
        with pytest.raises(ValueError, match=r"^set: the scenario key 'vehicle.mass=2' contains '='") as e:
            call()
        assert not isinstance(e.value, quadforce.ScenarioError)  # refused before the reader
    with pytest.raises(ValueError, match=r"^params: the scenario key 'vehicle.mass=2' contains '='"):
        quadforce.VectorEnv("paper-force", 2, params={"vehicle.mass=2": "1,2"})


# -- NUL in a name: refused, with the whole name ----------------------------------------------

def test_a_nul_in_a_name_is_refused_with_the_whole_name(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(quadforce.load("paper-force").to_yaml())
    cases = [
        (lambda: quadforce.load("paper-force\0junk"), r"^load: 'paper-force\\x00junk' contains a NUL"),
        # a file that exists under the name cut at the NUL: never opened
        (lambda: quadforce.load(str(path) + "\0.txt"), r"^load: '.*mine\.yaml\\x00\.txt' contains a NUL"),
        (lambda: quadforce.run("paper-force\0junk"), r"^load: 'paper-force\\x00junk'"),
        (lambda: quadforce.load("paper-force", set={"vehicle.mass\0junk": 1}),
         r"^set: 'vehicle.mass\\x00junk' contains a NUL"),
        (lambda: quadforce.load("paper-force", set={"name": "a\0b"}),
         r"^set\['name'\]: 'a\\x00b' contains a NUL"),
        (lambda: quadforce.VectorEnv("paper-force", 2, action="rotor_thrusts\0x"),
         r"^VectorEnv: action: 'rotor_thrusts\\x00x' contains a NUL"),
        (lambda: quadforce.VectorEnv("paper-force", 2, params=["vehicle.mass=1,2\0x"]),
         r"^params\[0\]: 'vehicle.mass=1,2\\x00x' contains a NUL"),
    ]
    for call, match in cases:
        with pytest.raises(ValueError, match=match) as e:
            call()
        assert not isinstance(e.value, quadforce.ScenarioError)
    for cls in (quadforce.Measurement, quadforce.References, quadforce.ControlOutput):
        with pytest.raises(TypeError, match=r"^{}: no field 't_s\\x00junk'; the fields are".format(cls.__name__)):
            cls(**{"t_s\0junk": 1.0})


# -- objects made without __init__ raise, never read unconstructed memory ---------------------

UNINITIALISED = textwrap.dedent(r"""
    import sys
    import quadforce
    from quadforce import _quadforce

    s = quadforce.load("paper-force")
    m, r = quadforce.Measurement(), quadforce.References()
    # Every class with an instance to make: (class, calls of it on an uninitialised instance).
    calls = {
        "Scenario": ["name", "description", "duration_s", "physics_dt_s", "control_dt_s",
                     "output_dt_s", "controller_kind", "to_yaml()", "__repr__()", "__eq__(s)",
                     "__getstate__()"],
        "Measurement": ["t_s", "position_W_m", "quaternion_WB", "f_contact_N", "__repr__()"],
        "References": ["z_m", "force_N", "__repr__()"],
        "ControlOutput": ["rotor_thrust_N", "U", "z_c_m", "force_control_engaged", "__repr__()",
                          "setattr:z_c_m", "setattr:rotor_thrust_N"],
        "PaperController": ["control_dt_s", "reset()", "update(0.0, m, r)"],
        "State": ["position_W_m", "roll_rad", "rotor_thrust_N"],
        "Contact": ["penetration_m", "normal_force_N", "force_W_N"],
        "_SimulatorCore": ["time_s", "tick", "end", "cause", "measurement", "state", "contact",
                           "command_N", "saturated", "scenario", "reset()", "step([1, 1, 1, 1])"],
        "_VectorEnvCore": ["num_envs", "thrust_limits", "control_every", "reset_all()",
                           "observations()", "step([[1, 1, 1, 1]])", "reseed(1)",
                           "parameter_values()", "divergences()", "scenario(0)"],
        "Simulator": ["time_s", "done", "state", "measurement", "step([1, 1, 1, 1])", "reset()"],
        "VectorEnv": ["reset()", "step([[1, 1, 1, 1]])"],
    }
    # An uninitialised object handed to a function that takes an initialised one.
    arguments = {
        "Scenario": ["quadforce.run(x)", "quadforce.load(x, set={'duration': 1})",
                     "quadforce.PaperController(x)", "quadforce.Simulator(x)", "s == x"],
        "Measurement": ["quadforce.PaperController(s).update(0.0, x, r)"],
        "References": ["quadforce.PaperController(s).update(0.0, m, x)"],
        "ControlOutput": ["quadforce.run(s, set={'duration': 0.01}, controller=lambda t, m, r: x)"],
    }
    failures = 0
    for name, tried in calls.items():
        cls = getattr(quadforce, name, None) or getattr(_quadforce, name)
        for call in tried:
            x = cls.__new__(cls)
            try:
                if call.startswith("setattr:"):
                    setattr(x, call[8:], 1.0 if call == "setattr:z_c_m" else [1, 2, 3, 4])
                else:
                    value = eval("x." + call)
                print("FAIL", name, call, "gave", repr(value)[:60])
                failures += 1
            except (TypeError, AttributeError) as e:
                if "without __init__" not in str(e):
                    print("FAIL", name, call, "raised", type(e).__name__, e)
                    failures += 1
    for name, tried in arguments.items():
        cls = getattr(quadforce, name)
        for call in tried:
            x = cls.__new__(cls)
            try:
                value = eval(call)
                print("FAIL", name, call, "gave", repr(value)[:60])
                failures += 1
            except TypeError as e:
                if "without __init__" not in str(e):
                    print("FAIL", name, call, "raised", type(e).__name__, e)
                    failures += 1
    print("failures:", failures)
    sys.exit(1 if failures else 0)
""")


def test_objects_made_without_init_raise_instead_of_reading_unconstructed_memory():
    # In a subprocess: reading unconstructed memory may crash the interpreter.
    p = subprocess.run([sys.executable, "-c", UNINITIALISED], capture_output=True, text=True,
                       timeout=60, env=dict(os.environ))
    assert p.returncode == 0, "exit status {}\n{}{}".format(p.returncode, p.stdout, p.stderr)
