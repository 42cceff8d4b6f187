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

