"""Bad input raises quadforce.ScenarioError (a ValueError) with the CLI's message."""
import pytest

import quadforce


def bad_yaml(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: bad\nduration: [1, 2\n")
    return str(path)


def wrong_type(tmp_path):
    path = tmp_path / "wrong.yaml"
    text = quadforce.load("paper-altitude").to_yaml().replace("duration: 20", "duration: long")
    path.write_text(text)
    return str(path)


# (name, scenario or a function of tmp_path giving one, set= dict, the CLI's --set texts)
CASES = [
    ("unknown name", "no-such-scenario", None, []),
    ("missing file", "missing/paper.yaml", None, []),
    ("unknown key", "paper-force", {"vehicle.nosuch": 1}, ["vehicle.nosuch=1"]),
    ("wrong type", "paper-force", {"vehicle.mass": "heavy"}, ["vehicle.mass=heavy"]),
    ("out of range", "paper-force", {"vehicle.mass": -1.0}, ["vehicle.mass=-1.0"]),
    ("unknown controller.kind", "paper-force", {"controller.kind": "mine"}, ["controller.kind=mine"]),
    ("inconsistent periods", "paper-force", {"control_dt": 0.0015}, ["control_dt=0.0015"]),
    ("YAML syntax error, with its line", bad_yaml, None, []),
    ("wrong type in a file", wrong_type, None, []),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_message_is_the_clis(case, cli_run, tmp_path):
    _, scenario, overrides, sets = case
    if callable(scenario):
        scenario = scenario(tmp_path)
    args = [a for s in sets for a in ("--set", s)]
    cli = cli_run(scenario, *args)
    assert cli.returncode == 1
    with pytest.raises(quadforce.ScenarioError) as run_error:
        quadforce.run(scenario, set=overrides)
    assert str(run_error.value) == cli.error
    assert isinstance(run_error.value, ValueError)
    with pytest.raises(quadforce.ScenarioError) as load_error:
        quadforce.load(scenario, set=overrides)
    assert str(load_error.value) == cli.error


def test_wrong_argument_types():
    with pytest.raises(TypeError, match="load"):
        quadforce.load(42)
    with pytest.raises(TypeError, match="controller"):
        quadforce.run("paper-altitude", controller=42)
    with pytest.raises(TypeError):
        quadforce.PaperController("paper-force")  # a Scenario, from load()
