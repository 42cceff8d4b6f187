"""A controller kind's parameters (controller.params, issue 26) through quadforce.load: set=
goes through the CLI's --set machinery, so its verdicts are `quadforce validate`'s, message for
message. This module registers only the built-in kind `paper`, which has no parameters: a
parameter accepted by its kind is tested in C++ (tests/kinds, through the same reader call as
quadforce.load) and with the example's kind in tests/install."""
import subprocess

import pytest

import quadforce


def validate_error(cli_path, scenario, *sets):
    args = [cli_path, "validate", scenario] + [a for s in sets for a in ("--set", s)]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 1, done.stdout
    prefix = "quadforce: error: "
    assert done.stderr.startswith(prefix)
    return done.stderr[len(prefix):].rstrip("\n")


def test_the_paper_kind_has_no_parameters():
    s = quadforce.load("paper-force")
    assert s.controller_kind == "paper"
    assert s.controller_params == {}
    # An empty mapping is no parameter at all: accepted, and the same scenario.
    assert quadforce.load("paper-force", set={"controller.params": {}}) == s
    assert "params:" not in s.to_yaml()


@pytest.mark.parametrize("sets", [
    {"controller.params.feedforward_gain": 0.5},
    {"controller.params": {"gain": 1}},
    {"controller.params": 3},
])
def test_a_parameter_the_kind_does_not_declare_is_refused_as_the_cli_refuses_it(cli_path, sets):
    with pytest.raises(quadforce.ScenarioError) as e:
        quadforce.load("paper-force", set=sets)
    texts = []
    for key, value in sets.items():
        if isinstance(value, dict):
            value = "{" + ", ".join("{}: {}".format(k, v) for k, v in value.items()) + "}"
        texts.append("{}={}".format(key, value))
    assert str(e.value) == validate_error(cli_path, "paper-force", *texts)
    assert "controller.params" in str(e.value)


def test_a_file_with_a_parameter_of_no_kind_is_refused_at_its_line(cli_path, tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text("duration: 1\nphysics_dt: 0.001\ncontrol_dt: 0.001\nreferences:\n  z: 1\n"
                    "controller:\n  params:\n    gain: 0.5\n")
    with pytest.raises(quadforce.ScenarioError) as e:
        quadforce.load(str(path))
    assert str(e.value) == validate_error(cli_path, str(path))
    assert str(e.value) == (str(path) + ":8: controller.params.gain: unknown key 'gain'; the "
                            "parameters of controller kind 'paper' are: none")
