"""quadforce.load gives `quadforce validate`'s verdict, the controller's own checks included:
values each in range whose combination the hybrid force mode refuses (on main, load accepted
them and only a run refused, without file or line)."""
import subprocess

import pytest

import quadforce

HYBRID = """name: hybrid-file
duration: 1
physics_dt: 0.001
control_dt: 0.001
references:
  z: 5
  force: 5
controller:
  derivative: measurement
force_control:
  mode: hybrid
  hybrid:
    approach_speed: 0.2
    contact_speed: 0.3
"""


def validate_error(cli_path, scenario, *sets):
    args = [cli_path, "validate", scenario] + [a for s in sets for a in ("--set", s)]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 1
    prefix = "quadforce: error: "
    assert done.stderr.startswith(prefix)
    return done.stderr[len(prefix):].rstrip("\n")


def test_a_file_the_controller_refuses_is_refused_at_its_line(cli_path, tmp_path):
    path = tmp_path / "hybrid.yaml"
    path.write_text(HYBRID)
    with pytest.raises(quadforce.ScenarioError) as e:
        quadforce.load(str(path))
    assert str(e.value) == validate_error(cli_path, str(path))
    assert str(e.value).startswith(str(path) + ":14: force_control.hybrid.contact_speed: "
                                   "expected at most force_control.hybrid.approach_speed")


def test_a_set_the_controller_refuses_is_named_as_the_clis(cli_path):
    with pytest.raises(quadforce.ScenarioError) as e:
        quadforce.load("force-robust", set={"force_control.engage.mode": "always"})
    assert str(e.value) == validate_error(cli_path, "force-robust",
                                          "force_control.engage.mode=always")
    assert "force_control.engage.mode: expected on_contact with mode hybrid" in str(e.value)
