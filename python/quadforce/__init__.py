"""quadforce: simulate and control a quadrotor in contact with its environment, from Python.

The same C++ core as the ``quadforce`` command line, with its results as numpy arrays::

    import quadforce
    quadforce.scenarios()                          # ['force-robust', 'paper-altitude', ...]
    s = quadforce.load("paper-force", set={"vehicle.mass": 1.2})
    r = quadforce.run(s)                           # or run("paper-force", set={...})
    r.trajectory["f_contact"]                      # numpy: trajectory.csv's columns
    r.summary["peak_force_N"]                      # summary.json's keys

A controller of your own, called once per control period::

    def hover(t_s, measurement, references):
        return [m * g / 4] * 4                     # rotor thrusts F_F, F_B, F_R, F_L (N)
    quadforce.run("paper-altitude", controller=hover)

Units are SI and frames those of docs/conventions.md (world W z up; body B x forward, y left,
z up). Bad input raises ScenarioError (a ValueError) with the CLI's message; a run that leaves
the scenario's envelope raises DivergenceError with the trajectory up to then.
"""

import json as _json
import numbers as _numbers
import os as _os
from collections.abc import Mapping as _Mapping

from . import _checks, _quadforce
from ._quadforce import (
    ControlOutput,
    Measurement,
    PaperController,
    References,
    Scenario,
    ScenarioError,
)

# The extension's classes present themselves as quadforce's (tracebacks, help, repr).
for _cls in (ControlOutput, Measurement, PaperController, References, Scenario, ScenarioError):
    _cls.__module__ = __name__
del _cls

__all__ = [
    "ControlOutput",
    "DivergenceError",
    "Measurement",
    "PaperController",
    "References",
    "Result",
    "Scenario",
    "ScenarioError",
    "load",
    "run",
    "scenarios",
]

# The step-by-step simulator and the vector environment (stepping.py, on the C++ EpisodeBatch).
from ._quadforce import Contact, State  # noqa: E402
from .stepping import Box, Simulator, VectorEnv  # noqa: E402

for _cls in (Contact, State):
    _cls.__module__ = __name__
del _cls
__all__ += ["Box", "Contact", "Simulator", "State", "VectorEnv"]


class DivergenceError(RuntimeError):
    """A run that left the scenario's envelope, or whose state or rotor commands stopped being
    finite, and was stopped there (the CLI's exit status 3).

    str(e) is the CLI's message. Attributes:
      time_s      the time of the divergence (s)
      cause       what diverged (str), e.g. "tilt 1.47 rad exceeds envelope.max_tilt 0.1 rad"
      trajectory  the trajectory up to the divergence (every row finite), as Result.trajectory
      summary     summary.json's dict of the run up to then (status "diverged")
      scenario    the Scenario that ran
    """

    def __init__(self, message, time_s, cause, trajectory, summary, scenario):
        super().__init__(message)
        self.time_s = time_s
        self.cause = cause
        self.trajectory = trajectory
        self.summary = summary
        self.scenario = scenario


class Result:
    """What run() returns.

    trajectory  numpy structured array, one element per output sample (every output_dt_s),
                fields = trajectory.csv's columns in order (t, x, y, z, ..., force_control_engaged),
                all float64 and bit for bit the CLI's values: r.trajectory["z"]
    summary     dict: summary.json's keys and values (wall_time_s is this run's wall time)
    scenario    the Scenario that ran
    """

    __slots__ = ("trajectory", "summary", "scenario")

    def __init__(self, trajectory, summary, scenario):
        self.trajectory = trajectory
        self.summary = summary
        self.scenario = scenario

    def __repr__(self):
        return "<quadforce.Result of '{}': {} samples, status {}>".format(
            self.scenario.name, len(self.trajectory), self.summary.get("status"))


def scenarios():
    """The built-in scenarios' names (list of str, sorted); each is a name load() and run() take."""
    return list(_quadforce._scenarios())


def _yaml_text(value, key):
    """One --set value's text: numbers in repr() form (infinities and NaN as YAML's .inf,
    -.inf, .nan), bools true/false, None null, lists and tuples as YAML flow lists, dicts as
    flow maps, strings as given."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, _numbers.Integral):
        return str(int(value))
    if isinstance(value, _numbers.Real):
        x = float(value)
        if x != x:
            return ".nan"
        if x in (float("inf"), float("-inf")):
            return ".inf" if x > 0 else "-.inf"
        return repr(x)
    if isinstance(value, str):
        return _checks.text(value, "set[{!r}]".format(key))
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_text(v, key) for v in value) + "]"
    if isinstance(value, _Mapping):
        return "{" + ", ".join("{}: {}".format(k, _yaml_text(v, key)) for k, v in value.items()) + "}"
    if hasattr(value, "tolist") and hasattr(value, "ndim") and value.ndim <= 1:  # numpy
        return _yaml_text(value.tolist(), key)
    raise TypeError(
        "set[{!r}]: expected a number, bool, None, str, or a list, tuple or dict of them, got {}"
        .format(key, type(value).__name__))


def _overrides(set):
    """The --set texts of a set= dict, in its order."""
    if set is None:
        return []
    if not isinstance(set, _Mapping):
        raise TypeError("set: expected a dict of scenario key -> value (e.g. "
                        "{{'vehicle.mass': 1.2}}), got {}".format(type(set).__name__))
    texts = []
    for key, value in set.items():
        if not isinstance(key, str):
            raise TypeError("set: keys are scenario keys as str (e.g. 'vehicle.mass'), got {!r}"
                            .format(key))
        _checks.key(key, "set")
        texts.append(key + "=" + _yaml_text(value, key))
    return texts


def load(name_or_path, set=None):
    """load(name_or_path, set=None) -> Scenario

    A built-in scenario (a name from scenarios()) or a YAML file (str or os.PathLike), checked
    as `quadforce validate` checks it. Built-in names win over files of the same name.

    set: a dict of scenario keys (dotted, as in docs/scenario-format.md) to values, applied in
    order like the CLI's --set key=value: numbers are written in repr() form (infinities and
    NaN as .inf, -.inf, .nan), bools as true/false, None as null, lists and tuples as YAML flow
    lists, dicts as flow maps, strings as given (parsed as YAML):
        load("paper-force", set={"vehicle.mass": 1.2, "vehicle.inertia": [0.02, 0.02, 0.04]})
    A Scenario may be passed too: set= then applies to its resolved text (to_yaml()).

    Raises ScenarioError (a ValueError) with the CLI's message for an unknown name, a file that
    cannot be read, a YAML error, an unknown key, a value of the wrong type or out of range,
    an unknown controller.kind, or values that `quadforce run` would refuse at its start (the
    controller's own checks, such as the hybrid mode's contact_speed <= approach_speed): the
    same verdict and message as `quadforce validate`, file:line: key: what was expected.
    TypeError for a set= that is not such a dict.
    """
    overrides = _overrides(set)
    if isinstance(name_or_path, Scenario):
        return _quadforce._reload(name_or_path, overrides) if overrides else name_or_path
    if isinstance(name_or_path, (str, _os.PathLike)):
        return _quadforce._load(_checks.text(_os.fsdecode(name_or_path), "load"), overrides)
    raise TypeError("load: expected a built-in scenario name, a path or a Scenario, got {}"
                    .format(type(name_or_path).__name__))


def run(scenario, set=None, controller=None):
    """run(scenario, set=None, controller=None) -> Result

    Runs a whole scenario, as `quadforce run` does, and returns its Result: .trajectory (numpy
    structured array with trajectory.csv's columns, bit for bit the CLI's numbers), .summary
    (summary.json as a dict), .scenario.

    scenario: a built-in name, a YAML path or a Scenario; set=: overrides as in load().

    controller: None runs the scenario's own controller (controller.kind), in C++ without
    holding the GIL (other Python threads run meanwhile). Ctrl-C (or another signal whose
    handler raises) stops any run within about 10 ms of its work, with KeyboardInterrupt.
    Otherwise a Python controller, called once per control period (at
    t = 0, control_dt_s, 2 control_dt_s, ...) with the GIL held:
        controller(t_s, measurement, references)
    or, for an object with an update() method (a PaperController), controller.update(t_s,
    measurement, references). measurement is a Measurement (the measured state and contact
    wrench), references a References (the scenario's schedules at t_s). It returns either
    4 rotor thrust commands (F_F, F_B, F_R, F_L) in N, before the rotors' thrust limits (any
    sequence of 4 finite real numbers: int, float or numpy numbers; no str, bool or complex),
    or a ControlOutput: then its logged signals (U, z_c_m,
    z_cmd_m, force_control_engaged) go into the trajectory too. A controller with a reset()
    method is reset before the run. The command is held for one control period.

    Raises:
      ScenarioError    bad scenario, file or set= (the CLI's message)
      DivergenceError  the run diverged; it holds the trajectory and summary up to then
      TypeError, ValueError  the controller returned something else than 4 finite numbers
                       or a ControlOutput (the message says what was expected)
      any exception the controller raised (the run stops at that update)
    """
    s = load(scenario, set)
    fn = None
    if controller is not None:
        update = getattr(controller, "update", None)
        if callable(update) and not callable(controller):
            fn = update
        elif callable(controller):
            fn = controller
        else:
            raise TypeError("controller: expected a function fn(t_s, measurement, references) "
                            "or an object with update(t_s, measurement, references), got {}"
                            .format(type(controller).__name__))
        reset = getattr(controller, "reset", None)
        if callable(reset):
            reset()
    trajectory, summary_text, diverged = _quadforce._run(s, fn)
    summary = _json.loads(summary_text)
    if diverged is not None:
        time_s, cause, message = diverged
        raise DivergenceError(message, time_s, cause, trajectory, summary, s)
    return Result(trajectory, summary, s)

