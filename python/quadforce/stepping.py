"""Step-by-step simulation: quadforce.Simulator (one episode, your controller in the loop) and
quadforce.VectorEnv (many episodes at once, Gymnasium's vector-environment API without
depending on gymnasium). Both run on the C++ core's EpisodeBatch: the episodes advance in SIMD
lanes, four at a time, each with the bits of the same episode run by quadforce.run().
"""

import json as _json
import os as _os
import random as _random

import numpy as _np

from . import _checks, _quadforce

# The largest num_envs: each episode holds its own scenario and simulator (about 8 kB), so
# 2**20 episodes already take some 8 GB; a larger count is a mistake, not a study.
MAX_NUM_ENVS = 2 ** 20


class _Uninitialised:
    """__getattr__ of the classes below: an object made by cls.__new__(cls), without
    __init__, has no core; say so instead of "no attribute '_core'"."""

    def __getattr__(self, name):
        if name.startswith("__") or "_core" in self.__dict__:
            raise AttributeError(name)
        raise AttributeError("quadforce.{0}: this object was made without __init__ (as by "
                             "{0}.__new__({0})) and holds no episode; call {0}(...)"
                             .format(type(self).__name__))


def _scenario(scenario, set):
    from . import load  # the package's loader (set= dicts, the CLI's messages)

    return load(scenario, set)


def _record_dir(record, name):
    """record=: None, or a directory path (str or os.PathLike)."""
    if record is None:
        return None
    if isinstance(record, (str, _os.PathLike)):
        path = _os.fspath(record)
        if isinstance(path, str) and path:
            return path
    raise TypeError("{}: record: expected None or a directory path (str or os.PathLike), got {!r}"
                    .format(name, record))


class Simulator(_Uninitialised):
    """Simulator(scenario, set=None, record=None): one episode, stepped one control period at
    a time.

        sim = quadforce.Simulator("paper-force")
        while sim.step([4.0, 4.0, 4.0, 4.0]):   # F_F, F_B, F_R, F_L (N), held for control_dt_s
            print(sim.time_s, sim.state.position_W_m[2], sim.contact.normal_force_N)

    scenario: a built-in name, a YAML path or a Scenario (set= as in quadforce.load). The
    scenario's vehicle, surface, initial state, envelope and duration apply; its controller does
    not run (you are the controller). The rotor commands pass the scenario's thrust limits and
    motor lag. Frames and units: docs/conventions.md (world z up; body x forward, y left, z up;
    SI units).

    record: None, or a directory DIR: each episode, from its start (construction or reset())
    to its end (duration reached, or diverged), is written into DIR/episode-000000,
    DIR/episode-000001, ... (numbered in the order they end) with the files of `quadforce run
    --out` (trajectory.csv, summary.json, scenario.yaml; docs/outputs.md), so that `quadforce
    plot`, `view` and `export` work on it. An episode reset before its end is not written.
    `recorded` lists the directories written. The trajectory is the run's for the same
    commands (output.dt as the scenario's), with the control columns of a controller without
    logged signals (the command, its wrench u_*, z_cmd = z_ref); at the last tick, when it is
    a control tick, no command is asked for and the row shows the one held.

    Raises ScenarioError for a bad scenario, OSError when DIR cannot be written into.
    """

    def __init__(self, scenario, set=None, record=None):
        self.scenario = _scenario(scenario, set)
        self._core = _quadforce._SimulatorCore(self.scenario, _record_dir(record, "Simulator"))

    @property
    def recorded(self):
        """The run directories written by record= so far, in order (a list of str)."""
        return list(self._core.recorded)

    def reset(self):
        """Back to the scenario's initial state at t = 0."""
        self._core.reset()

    def step(self, rotor_thrusts_N):
        """Holds these 4 rotor thrust commands (F_F, F_B, F_R, F_L in N, before the thrust
        limits) for one control period. Returns True while the episode runs, False once it has
        reached the scenario's duration (the last period may be shorter). Raises
        DivergenceError (with time_s and cause; no trajectory) when the vehicle leaves the
        envelope or a command is not finite, and ValueError when the episode has already ended
        (call reset()).

        rotor_thrusts_N: exactly 4 real numbers (int, float, numpy integers or floats), as a
        sequence, a numpy array of shape (4,) or an iterable (read no further than a fifth);
        TypeError for a str, bool, complex, datetime, dict or set, ValueError for another
        shape. A Simulator is stepped from one thread at a time (the GIL serialises its
        steps)."""
        end = self._core.step(rotor_thrusts_N)
        if end == "diverged":
            from . import DivergenceError

            raise DivergenceError(self._core.divergence_message, self._core.time_s,
                                  self._core.cause, None, self.summary, self.scenario)
        return end == "running"

    @property
    def time_s(self):
        """The time now (s): physics ticks times physics_dt_s."""
        return self._core.time_s

    time = time_s

    @property
    def done(self):
        """Whether the episode has ended (duration reached, or diverged)."""
        return self._core.end != "running"

    @property
    def summary(self):
        """summary.json's dict of the episode once it has ended (duration reached, or
        diverged), else None: the metrics run() gives for the same commands, bit for bit;
        wall_time_s is the time spent in its steps."""
        text = self._core.summary_json
        return None if text is None else _json.loads(text)

    @property
    def state(self):
        """The true state now (quadforce.State: position_W_m, velocity_W_m_s, quaternion_WB,
        body_rates_B_rad_s, rotor_thrust_N, roll_rad, pitch_rad, yaw_rad)."""
        return self._core.state

    @property
    def measurement(self):
        """What a controller is given now (quadforce.Measurement): with the scenario's ideal
        sensors, the true state and contact wrench."""
        return self._core.measurement

    @property
    def references(self):
        """The scenario's reference schedules now (quadforce.References)."""
        return self._core.references

    @property
    def contact(self):
        """The true contact now (quadforce.Contact: penetration_m, normal_force_N, force_W_N,
        torque_B_Nm)."""
        return self._core.contact

    @property
    def command_N(self):
        """The rotor command in force, after the thrust limits (N), shape (4,)."""
        return self._core.command_N

    @property
    def saturated(self):
        """Whether the thrust limits clip the command in force."""
        return self._core.saturated


class Box:
    """The bounds and shape of an array space (what gymnasium.spaces.Box describes): low, high
    (numpy arrays of `shape`), shape, dtype. contains(x) tells whether x lies within."""

    def __init__(self, low, high, shape, dtype=_np.float64):
        self.shape = tuple(shape)
        self.dtype = _np.dtype(dtype)
        self.low = _np.broadcast_to(_np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = _np.broadcast_to(_np.asarray(high, dtype=self.dtype), self.shape).copy()

    def contains(self, x):
        x = _np.asarray(x)
        return x.shape == self.shape and bool(_np.all(x >= self.low) and _np.all(x <= self.high))

    def __repr__(self):
        return "Box(shape={}, dtype={})".format(self.shape, self.dtype)


OBSERVATION_NAMES = tuple(_quadforce._VectorEnvCore.observation_names)


def _param_arguments(params):
    """The sweep SPEC arguments "key=SPEC" of a params= dict (key -> SPEC) or list of
    "key=SPEC" strings."""
    if params is None:
        return []
    if isinstance(params, dict):
        return [_checks.key(k, "params") + "=" + _checks.text(v, "params[{!r}]".format(k))
                for k, v in params.items()]
    if isinstance(params, (str, bytes)) or not isinstance(params, (list, tuple)):
        raise TypeError("params: expected a list of 'key=SPEC' strings or a dict key -> SPEC, "
                        "got {}".format(type(params).__name__))
    return [_checks.text(p, "params[{}]".format(i)) for i, p in enumerate(params)]


def _seed(seed, name):
    """A seed: None (drawn from the system's entropy) or an int in [0, 2**64 - 1]."""
    if seed is None:
        return _random.SystemRandom().getrandbits(64)
    return _checks.integer(seed, name, 0, 2 ** 64 - 1)


class VectorEnv(_Uninitialised):
    """VectorEnv(scenario, num_envs, set=None, action="rotor_thrusts", seed=None, params=None,
    reward=None, record=None, record_env=0): num_envs episodes of one scenario stepped together, with Gymnasium's
    vector-environment API (reset, step, spaces) and no dependency on gymnasium.

    scenario, set=: as in quadforce.load.
    action: "rotor_thrusts", actions of shape (num_envs, 4): the rotor thrust commands F_F, F_B,
        F_R, F_L (N), before the thrust limits; or "force_setpoint", shape (num_envs, 1) (or
        (num_envs,)): the desired contact force f_d (N) given to the scenario's paper
        controller in place of its references.force schedule (its force loop then acts as the
        paper's). Either is held for one control period (control_dt_s) per step.
    params: per-episode parameters, the sweep's SPEC strings (a list of "key=SPEC" str, or a
        dict key -> SPEC str; docs/sweeps.md): random forms (uniform:lo:hi, loguniform:lo:hi,
        normal:mean:sd) are drawn anew at every reset of an episode from the episode's own
        random stream; a list or range gives episode i its value i modulo the count.
            params=["vehicle.mass=uniform:0.9:1.1",
                    "environment.surface.stiffness=loguniform:100:100000"]
    num_envs: an int in [1, 2**20] (TypeError for a float, bool or str, ValueError outside).
    seed: the random streams' seed, an int in [0, 2**64 - 1]; None draws one. reset(seed=s)
        seeds them again; VectorEnv(..., seed=s).reset() and reset(seed=s) draw the same
        parameters. reset() takes no options (options must be None).
    The episodes run in SIMD lanes, four at a time: they must share the physics and control
    periods, motor-lag setting, kind of surface and (force_setpoint) controller structure, and
    with more than one environment their tools must sit at the centre of gravity
    (ScenarioError names the key otherwise).
    reward: None for the default, or a function reward(obs, actions, info) -> (num_envs,) array.
    record: None, or a directory DIR: each episode of env `record_env` (an int in [0,
        num_envs - 1]) that reaches its end by its duration or a divergence is written into
        DIR/episode-000000, ... with the files of `quadforce run --out`, as Simulator's record=
        (with force_setpoint, the law's own signals in the control columns); `recorded` lists
        them. Its scenario.yaml holds the episode's drawn parameters; summary.json's
        wall_time_s is null. An episode ended by an action that is not finite is not written.

    Observations, shape (num_envs, len(observation_names)), float64, named as trajectory.csv's
    columns: t, x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r, F_F, F_B, F_R, F_L, f_contact,
    f_desired, z_ref, yaw_ref (f_desired and the references are the scenario's schedules).

    Default reward, per step: -|f_contact - f_desired| / max(|f_desired|, 1 N) - tilt (rad) -
    0.1 while the thrust limits clip the command.

    Actions are real numbers of exactly the shape above (TypeError for str, bool, complex,
    datetime or dict values, ValueError for another shape). An env whose action is not finite
    (NaN, +-inf) ends terminated at that step, in either action mode, without being stepped:
    its observation is the one before, info["divergence"] says "the action holds a non-finite
    rotor thrust" or "... force setpoint f_d".

    One VectorEnv is stepped from one thread at a time: step() runs without the GIL, and a
    call from another thread meanwhile (step, reset, ...) raises RuntimeError instead of
    stepping the same episodes at once. Give each thread its own VectorEnv.

    Episodes end terminated (the vehicle left the envelope, or an action was not finite) or
    truncated (the scenario's duration). Auto-reset is Gymnasium's "next-step" mode (the
    default of gymnasium 1.x vector envs): the step that ends an episode returns its last
    observation with terminated or truncated set; the next step() starts it again from its
    initial state (with new random parameters), ignores its action, and returns its first
    observation with reward 0 and terminated = truncated = False; info["reset"] marks it.
    """

    def __init__(self, scenario, num_envs, set=None, action="rotor_thrusts", seed=None,
                 params=None, reward=None, record=None, record_env=0):
        self.num_envs = _checks.integer(num_envs, "VectorEnv: num_envs", 1, MAX_NUM_ENVS)
        record = _record_dir(record, "VectorEnv")
        record_env = _checks.integer(record_env, "VectorEnv: record_env", 0, self.num_envs - 1)
        if action not in ("rotor_thrusts", "force_setpoint"):
            _checks.text(action, "VectorEnv: action")
            raise ValueError("VectorEnv: action: expected 'rotor_thrusts' or 'force_setpoint', got {!r}"
                             .format(action))
        self.action_type = action
        self.seed = _seed(seed, "VectorEnv: seed")
        if reward is not None and not callable(reward):
            raise TypeError("VectorEnv: reward: expected None or a function reward(obs, actions, "
                            "info), got {}".format(type(reward).__name__))
        self.reward_function = reward
        self.scenario = _scenario(scenario, set)
        self._core = _quadforce._VectorEnvCore(self.scenario, self.num_envs,
                                               _param_arguments(params), action, self.seed,
                                               record, record_env)
        self.observation_names = OBSERVATION_NAMES
        if action == "rotor_thrusts":
            self.action_names = ("F_F", "F_B", "F_R", "F_L")
            low, high = self._core.thrust_limits  # -inf, inf for an ideal actuator
        else:
            self.action_names = ("f_desired",)
            low, high = 0.0, _np.inf
        n_act = len(self.action_names)
        self.action_low = _np.full(n_act, low)
        self.action_high = _np.full(n_act, high)
        n_obs = len(self.observation_names)
        self.single_observation_space = Box(-_np.inf, _np.inf, (n_obs,))
        self.single_action_space = Box(self.action_low, self.action_high, (n_act,))
        self.observation_space = Box(-_np.inf, _np.inf, (self.num_envs, n_obs))
        self.action_space = Box(_np.broadcast_to(self.action_low, (self.num_envs, n_act)),
                                _np.broadcast_to(self.action_high, (self.num_envs, n_act)),
                                (self.num_envs, n_act))
        self.control_dt_s = self.scenario.control_dt_s

    def reset(self, seed=None, options=None):
        """reset(seed=None) -> (obs, info): every episode from its initial state, random
        parameters drawn anew (seed, if given, seeds the random streams again first)."""
        if options is not None and options != {}:
            raise ValueError("VectorEnv.reset: options: expected None (this VectorEnv takes no "
                             "reset options; every episode restarts), got {!r}".format(options))
        if seed is not None:
            self.seed = _seed(seed, "VectorEnv.reset: seed")
            self._core.reseed(self.seed)
        obs = self._core.reset_all()
        return obs, self._info(_np.zeros(self.num_envs, dtype=bool))

    def step(self, actions):
        """step(actions) -> (obs, reward, terminated, truncated, info), all numpy arrays with
        num_envs rows; one control period for every episode (see the class's auto-reset)."""
        obs, reward, terminated, truncated, was_reset, actions = self._core.step(actions)
        info = self._info(was_reset)
        if terminated.any():
            info["divergence"] = self._core.divergences()
        if terminated.any() or truncated.any():
            # Each episode that ended on this step: its summary.json dict (None for the others).
            info["summary"] = [None if t is None else _json.loads(t) for t in self._core.summaries()]
        if self.reward_function is not None:
            reward = _quadforce._real_array(self.reward_function(obs, actions, info),
                                            [(self.num_envs,)], "VectorEnv: the reward function's return")
            reward = _np.where(was_reset, 0.0, reward)
        return obs, reward, terminated, truncated, info

    def _info(self, was_reset):
        info = {"reset": was_reset}
        names = self._core.parameter_names()
        if names:
            values = self._core.parameter_values()
            info["parameters"] = {name: values[:, j].copy() for j, name in enumerate(names)}
        return info

    @property
    def recorded(self):
        """The run directories written by record= so far, in order (a list of str)."""
        return list(self._core.recorded)

    def close(self):
        """Nothing to release (Gymnasium's API)."""
