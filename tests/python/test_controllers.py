"""Python controllers in the loop: the paper's through the callback, a hover, errors."""
import math

import numpy as np
import pytest

import quadforce
from conftest import bits, without_wall_time


@pytest.mark.parametrize("name", ["paper-force", "paper-altitude"])
def test_paper_controller_through_python_is_the_built_in_run(name):
    built_in = quadforce.run(name)
    s = quadforce.load(name)
    paper = quadforce.PaperController(s)
    calls = []

    def fn(t_s, measurement, references):
        calls.append(t_s)
        return paper.update(t_s, measurement, references)

    r = quadforce.run(s, controller=fn)
    # Every column, the logged z_c, z_cmd, U and engagement included, bit for bit.
    assert np.array_equal(bits(r.trajectory), bits(built_in.trajectory))
    assert without_wall_time(r.summary) == without_wall_time(built_in.summary)
    # Once per control period, t = k control_dt, from 0 to the last sample at the duration
    # (whose logged signals come from an update at that tick).
    assert len(calls) == round(s.duration_s / s.control_dt_s) + 1
    assert calls[:3] == [0.0, 0.001, 0.002]
    # The object itself as the controller: run() resets it first (it ran above).
    again = quadforce.run(s, controller=paper)
    assert np.array_equal(bits(again.trajectory), bits(built_in.trajectory))


def free_flight(**more):
    """paper-altitude without the ceiling (stiffness 0 removes the surface), from 1 m up."""
    return quadforce.load("paper-altitude", set={"environment.surface.stiffness": 0.0,
                                                 "initial.position": [0.0, 0.0, 1.0],
                                                 "duration": 5.0, **more})


def test_hover_at_m_g_over_4_stays_put():
    s = free_flight()
    m_kg, g_m_s2 = 1.0, 9.81  # paper-altitude's vehicle.mass and gravity
    assert "mass: 1  # kg" in s.to_yaml() and "gravity: 9.81" in s.to_yaml()
    seen = []

    def hover(t_s, measurement, references):
        seen.append((t_s, measurement.position_W_m[2], measurement.f_contact_N))
        return [m_kg * g_m_s2 / 4] * 4

    r = quadforce.run(s, controller=hover)
    t, z = r.trajectory["t"], r.trajectory["z"]
    # Level and equal thrusts: no torque, net vertical force m g - 4 (m g / 4), zero up to
    # rounding of a few ulps of g, so |a| <= 8 eps g and |z - z0| <= a T^2 / 2 (1e-13 m).
    bound_m = 0.5 * 8 * np.finfo(float).eps * g_m_s2 * s.duration_s ** 2
    assert np.abs(z - 1.0).max() <= bound_m
    assert np.abs(r.trajectory[["roll", "pitch", "yaw"]].tolist()).max() == 0.0
    # The measurement is the sampled state (ideal sensors; output_dt == control_dt).
    ts, zs, fs = map(np.array, zip(*seen))
    assert np.array_equal(ts, t) and np.array_equal(zs, z) and not fs.any()
    # No ControlOutput: the trajectory logs z_cmd = z_ref and the wrench of the commands.
    assert np.array_equal(r.trajectory["z_cmd"], r.trajectory["z_ref"])
    assert np.allclose(r.trajectory["u_T"][1:], m_kg * g_m_s2, rtol=4 * np.finfo(float).eps)


def test_one_percent_more_thrust_climbs_at_one_percent_of_g():
    s = free_flight()
    m_kg, g_m_s2, excess = 1.0, 9.81, 0.01

    def climb(t_s, measurement, references):
        return np.full(4, (1 + excess) * m_kg * g_m_s2 / 4)

    r = quadforce.run(s, controller=climb)
    t, z = r.trajectory["t"], r.trajectory["z"]
    # A constant acceleration a = excess g: z = z0 + a t^2 / 2, which RK4 integrates exactly
    # (up to rounding: relative 1e-12 of the 1.2 m climbed covers 5000 steps of ulps).
    expected = 1.0 + 0.5 * excess * g_m_s2 * t ** 2
    assert np.allclose(z, expected, rtol=0, atol=1e-12 * (expected[-1] - 1.0) * len(t))


def test_control_output_signals_are_logged():
    s = free_flight(duration=0.01)

    def fn(t_s, measurement, references):
        return quadforce.ControlOutput(rotor_thrust_N=[2.5] * 4, U=[10.0, 0.1, 0.2, 0.3],
                                       z_c_m=0.25, z_cmd_m=references.z_m + 0.25,
                                       force_control_engaged=True)

    tr = quadforce.run(s, controller=fn).trajectory[1:]  # the rows after the first update
    assert (tr["z_c"] == 0.25).all() and (tr["force_control_engaged"] == 1.0).all()
    assert np.array_equal(tr["z_cmd"], tr["z_ref"] + 0.25)
    assert (tr["u_T"] == 10.0).all() and (tr["u_psi"] == 0.3).all()


def test_exception_in_the_controller_propagates():
    class Boom(Exception):
        pass

    calls = []

    def fn(t_s, measurement, references):
        calls.append(t_s)
        if t_s >= 0.005:
            raise Boom("at {}".format(t_s))
        return [2.5] * 4

    with pytest.raises(Boom, match="at 0.005"):
        quadforce.run(free_flight(), controller=fn)
    assert len(calls) == 6  # the run stopped at the update that raised


@pytest.mark.parametrize("value, error, match", [
    ("abcd", TypeError, "expected 4 rotor thrusts"),
    (None, TypeError, "expected 4 rotor thrusts"),
    ([1.0, 2.0, 3.0], ValueError, r"expected 4 rotor thrusts .*got shape \(3,\)"),
    ([1.0, 2.0, "x", 4.0], TypeError, r"return value\[2\]: expected a real number, got str"),
    ([1.0, math.nan, 1.0, 1.0], ValueError, "finite"),
    (quadforce.ControlOutput(rotor_thrust_N=[math.inf, 0, 0, 0]), ValueError, "finite"),
])
def test_wrong_return_names_what_was_expected(value, error, match):
    with pytest.raises(error, match=match):
        quadforce.run(free_flight(duration=0.01), controller=lambda t, m, r: value)


def test_measurement_and_output_objects():
    m = quadforce.Measurement(t_s=2.0, position_W_m=[1.0, 2.0, 3.0], f_contact_N=4.0)
    assert m.t_s == 2.0 and m.position_W_m.tolist() == [1.0, 2.0, 3.0]
    assert m.quaternion_WB.tolist() == [0.0, 0.0, 0.0, 1.0] and m.cos_roll_cos_pitch == 1.0
    with pytest.raises(ValueError):
        m.position_W_m[0] = 5.0  # read-only: a copy that took writes would change nothing
    with pytest.raises(AttributeError):
        m.t_s = 1.0
    with pytest.raises(TypeError, match="no field 'z'"):
        quadforce.Measurement(z=1.0)
    with pytest.raises(ValueError, match=r"expected 3 real numbers, got shape \(2,\)"):
        quadforce.Measurement(position_W_m=[1.0, 2.0])
    o = quadforce.ControlOutput(rotor_thrust_N=(1, 2, 3, 4))
    o.z_c_m = 0.5
    o.rotor_thrust_N = [4.0, 3.0, 2.0, 1.0]
    assert o.rotor_thrust_N.tolist() == [4.0, 3.0, 2.0, 1.0] and o.z_c_m == 0.5
    assert np.isnan(o.U).all() and math.isnan(o.z_cmd_m) and o.force_control_engaged is False
    r = quadforce.References(z_m=5.0, force_N=5.0)
    assert (r.z_m, r.roll_rad, r.force_N) == (5.0, 0.0, 5.0)


def test_paper_controller_offline_at_hover():
    # At rest at the reference, level, no contact: the paper's altitude loop demands m g
    # (gravity compensation, eq. 4) and nothing else, so each rotor gets m g / 4.
    s = quadforce.load("paper-altitude")
    c = quadforce.PaperController(s)
    o = c.update(0.0, quadforce.Measurement(position_W_m=[0.0, 0.0, 4.98]),
                 quadforce.References(z_m=4.98))
    assert o.U[0] == pytest.approx(1.0 * 9.81, rel=1e-15)
    assert o.rotor_thrust_N == pytest.approx([9.81 / 4] * 4, rel=1e-15)
