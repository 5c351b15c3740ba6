"""Sharp's 1971 motorcycle (issue 12; docs/model/motorcycle.md)."""

import dataclasses
import importlib.util
import math
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst
from scipy.optimize import brentq

from motodyn_core import ducati_848
from motodyn_core import stability as stab
from motodyn_core import whipple
from motodyn_core.errors import ValidationError
from motodyn_core.sharp import (SHARP_1971, STATES, critical_speeds, from_setup, modes,
                                state_matrices, steer_torque_response, to_benchmark)
from motodyn_core.turning import turn_corrected

ROOT = pathlib.Path(__file__).resolve().parents[1]
LB = 4.4482216                   # N per lb


def eigenvalues(params, speeds):
    A, _ = state_matrices(params, np.atleast_1d(np.asarray(speeds, dtype=float)))
    return np.linalg.eigvals(A)


def mode(params, name, u):
    """The labelled mode's eigenvalue at one speed (motodyn_core.sharp.RULES)."""
    return complex(modes(params, [u]).mode(name, real_pair=True).eigenvalue[0])


def wobble(params, u):
    return mode(params, "wobble", u)


def weave(params, u):
    return mode(params, "weave", u)


def capsize(params, u):
    return mode(params, "capsize", u).real


# ---------------------------------------------------------------- the machine's data

def test_sharp_1971_is_the_appendix_in_si():
    p = SHARP_1971
    assert p.front_mass == pytest.approx(30.65, abs=0.01)       # 2.1 slug
    assert p.rear_mass == pytest.approx(217.45, abs=0.01)       # 14.9 slug
    assert p.rear_roll_inertia == pytest.approx(31.18, abs=0.01)
    assert p.rear_yaw_inertia == pytest.approx(21.07, abs=0.01)
    assert p.front_cornering_stiffness == pytest.approx(11174, abs=1)
    assert p.steering_damping == pytest.approx(6.78, abs=0.01)
    assert p.front_relaxation_length == pytest.approx(0.24384)
    # The front frame centre is placed to give Sharp's static front load Z_f = 226 lb.
    assert p.front_load / LB == pytest.approx(226.0, abs=0.1)


def test_table_9_placement_gives_sharps_front_load_too():
    p = from_setup(ducati_848())
    assert p.front_load / LB == pytest.approx(226.0, abs=1.0)
    # ...and puts the front frame centre within 1 cm along and 2 cm up of SHARP_1971's.
    assert abs(p.front_cg_x - SHARP_1971.front_cg_x) < 0.01
    assert abs(p.front_cg_height - SHARP_1971.front_cg_height) < 0.02


def test_from_setup_reads_chassis_tyres_and_vehicle():
    s = ducati_848()
    p = from_setup(s)
    assert (p.front_wheel_radius, p.rear_wheel_radius) == pytest.approx((0.2999, 0.3149))
    assert p.gravity == s.vehicle.gravity and p.wheelbase == s.vehicle.wheelbase
    assert p.rear_mass == 217.5 and p.front_cornering_stiffness == 11200.0
    s2 = dataclasses.replace(s, chassis=dataclasses.replace(s.chassis, front_relaxation_length=0.5,
                                                            steering_damping=20.0),
                             tyres=dataclasses.replace(s.tyres, rear="190/50 ZR17"))
    p2 = from_setup(s2)
    assert p2.front_relaxation_length == 0.5 and p2.rear_relaxation_length == 0.244
    assert p2.steering_damping == 20.0
    assert p2.rear_wheel_radius == pytest.approx((17 * 25.4 + 2 * 95) / 2000)


# ---------------------------------------------------------------- shapes and structure

def test_shapes_and_scalar_in_scalar_out():
    A, B = state_matrices(SHARP_1971, np.linspace(1, 60, 7))
    assert A.shape == (7, 8, 8) and B.shape == (7, 8, 1)
    a, b = state_matrices(SHARP_1971, 20.0)
    assert a.shape == (8, 8) and b.shape == (8, 1)
    np.testing.assert_allclose(a, state_matrices(SHARP_1971, [5.0, 20.0])[0][1], rtol=0, atol=0)
    assert len(STATES) == 8 and STATES[3] == "roll" and STATES[5] == "steer"


def test_kinematic_rows():
    A, B = state_matrices(SHARP_1971, 15.0)
    np.testing.assert_array_equal(A[3], np.eye(8)[2])    # d(roll)/dt = roll rate
    np.testing.assert_array_equal(A[5], np.eye(8)[4])    # d(steer)/dt = steer rate
    assert B[3, 0] == B[5, 0] == B[6, 0] == B[7, 0] == 0


def test_rear_tyre_lag_is_its_relaxation_equation():
    # (sigma/u) Y_r' + Y_r = C_r1 (-v/u) + C_r2 phi: the rear row is closed form.
    p, u = SHARP_1971, 17.0
    A, _ = state_matrices(p, u)
    s = p.rear_relaxation_length
    expect = np.zeros(8)
    expect[0] = -p.rear_cornering_stiffness / s
    expect[3] = p.rear_camber_stiffness * u / s
    expect[7] = -u / s
    np.testing.assert_allclose(A[7], expect, rtol=1e-12, atol=1e-9)


def test_roll_column_of_the_mechanics_is_gravity_only():
    # In the mechanical rows a roll angle acts only through gravity and the normal load
    # (both proportional to g); in the tyre rows only through the camber stiffness.
    p2 = dataclasses.replace(SHARP_1971, gravity=2 * SHARP_1971.gravity)
    A1, _ = state_matrices(SHARP_1971, 12.0)
    A2, _ = state_matrices(p2, 12.0)
    np.testing.assert_allclose(A2[:, 3], 2 * A1[:, 3] - np.where(np.arange(8) >= 6, A1[:, 3], 0),
                               rtol=1e-12, atol=1e-9)


# ---------------------------------------------------------------- Sharp 1971's published behaviour

@pytest.fixture(scope="module")
def critical():
    return critical_speeds(SHARP_1971, 0.5, 80.0)


def test_weave_unstable_at_walking_pace_and_stable_from_about_6_ms(critical):
    assert weave(SHARP_1971, 1.5).real > 1.0
    # Sharp: stable from about 6 m/s; MotorcycleLib's rigid-wheel model: 6.1 m/s. Tyre
    # compliance and relaxation shift it by a few tenths; +-0.6 m/s holds both.
    assert critical.weave == pytest.approx(6.0, abs=0.6)
    assert all(weave(SHARP_1971, u).real < 0 for u in (8, 20, 40, 60))


def test_capsize_mildly_divergent_from_about_10_ms(critical):
    # Sharp: about 10 m/s; MotorcycleLib: 10.3 m/s.
    assert critical.capsize == pytest.approx(10.2, abs=0.5)
    for u in (15, 30, 50):
        assert 0 < capsize(SHARP_1971, u) < 0.2        # mild: time to double above 3 s


def test_wobble_near_55_rads_losing_damping_unstable_near_50_ms(critical):
    freq = np.array([wobble(SHARP_1971, u).imag for u in (5, 10, 20, 30, 40, 50)])
    assert np.all((freq > 50) & (freq < 57))           # about 8.8 Hz, near-constant
    decay = np.array([wobble(SHARP_1971, u).real for u in (15, 20, 30, 40, 45)])
    assert np.all(np.diff(decay) > 0)                  # loses damping as speed rises
    # Sharp: unstable "somewhere above 50 m/s"; the crossing is shallow (real part
    # +0.1/s per m/s), so +-5 m/s.
    assert critical.wobble == pytest.approx(50.0, abs=5.0)


def test_steering_damper_moves_wobble_speed_up():
    stiff = dataclasses.replace(SHARP_1971, steering_damping=2 * SHARP_1971.steering_damping)
    assert wobble(stiff, 50.0).real < wobble(SHARP_1971, 50.0).real - 1.0


# ---------------------------------------------------------------- rigid-tyre limit: Whipple

def rigid(params, k):
    """Tyres k times stiffer laterally, relaxation k times shorter, no camber thrust, no damper."""
    return dataclasses.replace(
        params, front_cornering_stiffness=params.front_cornering_stiffness * k,
        rear_cornering_stiffness=params.rear_cornering_stiffness * k,
        front_camber_stiffness=0.0, rear_camber_stiffness=0.0,
        front_relaxation_length=params.front_relaxation_length / k,
        rear_relaxation_length=params.rear_relaxation_length / k, steering_damping=0.0)


@pytest.fixture(scope="module")
def bicycle_of_sharp():
    return to_benchmark(SHARP_1971)


def test_rigid_tyres_give_the_whipple_critical_speeds(bicycle_of_sharp):
    w = whipple.critical_speeds(bicycle_of_sharp, 20.0)
    # The Whipple model of Sharp's machine: weave 5.4325, capsize 10.3129 m/s.
    assert w.weave == pytest.approx(5.4325, abs=1e-4)
    assert w.capsize == pytest.approx(10.3129, abs=1e-4)
    gaps = []
    for k in (10.0, 1e4):
        m = critical_speeds(rigid(SHARP_1971, k), 0.5, 30.0)
        gaps.append(max(abs(m.weave - w.weave), abs(m.capsize - w.capsize)))
    # The gap closes as 1/k (tyre compliance): 7e-4 m/s at k = 10, below 1e-5 at k = 1e4.
    assert gaps[0] < 2e-3 and gaps[1] < 1e-5 and gaps[1] < gaps[0] / 100


def test_rigid_tyres_give_the_whipple_eigenvalues(bicycle_of_sharp):
    speeds = [3.0, 8.0, 15.0]
    b = whipple.modes(bicycle_of_sharp, speeds)
    m = modes(rigid(SHARP_1971, 1e4), speeds)
    for name in ("weave", "capsize"):
        np.testing.assert_allclose(m.mode(name, real_pair=True).eigenvalue,
                                   b.mode(name, real_pair=True).eigenvalue, rtol=1e-4, atol=1e-4)
    # The bicycle's castering root is the motorcycle's fast real steer root.
    np.testing.assert_allclose(m.mode("other 1").eigenvalue, b.mode("castering").eigenvalue,
                               rtol=1e-3)


def test_real_tyres_and_damper_move_the_critical_speeds(critical, bicycle_of_sharp):
    # The gap to Whipple that remains with Sharp's tyres and damper (docs/model/motorcycle.md):
    # the damper raises the weave speed by about 0.45 m/s, the camber thrust lowers the
    # capsize speed by about 0.23 m/s.
    w = whipple.critical_speeds(bicycle_of_sharp, 20.0)
    assert critical.weave - w.weave == pytest.approx(0.355, abs=0.02)
    assert critical.capsize - w.capsize == pytest.approx(-0.232, abs=0.02)


# ---------------------------------------------------------------- steady turning

def steady(setup, roll, speed):
    """(steer [rad], radius [m], torque [N m]) of turn_corrected and of the linear model."""
    d = brentq(lambda x: float(turn_corrected(setup, roll, x).speed) - speed, 1e-5,
               math.radians(20))
    c = turn_corrected(setup, roll, d)
    A, B = state_matrices(from_setup(setup), speed)
    x = -np.linalg.solve(A, B)[:, 0]                    # states per N m of steady torque
    torque = roll / x[3]
    return (d, float(c.radius), float(c.torque)), (x[5] * torque, speed / (x[1] * torque), torque)


def least_drag(setup):
    """The setup with the least aerodynamic drag it allows (C_D A 0.05 m^2, rho 0.5 kg/m^3)."""
    return dataclasses.replace(setup, vehicle=dataclasses.replace(setup.vehicle, drag_area=0.05,
                                                                  air_density=0.5))


@pytest.mark.parametrize("roll_deg", [1.0, 2.0])
@pytest.mark.parametrize("speed", [12.0, 15.0, 20.0])
def test_steady_turn_agrees_with_turn_corrected(roll_deg, speed):
    # The linear model has no drag; with the least drag a setup allows the two models
    # describe the same machine. Found: steer within 1.03 %, radius 0.04 %, torque 0.5 %; the
    # steer's last percent is that remaining drag (next test).
    (d, radius, torque), (d_lin, r_lin, t_lin) = steady(least_drag(ducati_848()),
                                                        math.radians(roll_deg), speed)
    assert d_lin == pytest.approx(d, rel=0.02)
    assert r_lin == pytest.approx(radius, rel=1e-3)
    assert t_lin == pytest.approx(torque, rel=0.01)


def test_drag_is_what_separates_the_steady_turns():
    # With the preset's drag the steer angles differ by 5.4 % at 15 m/s (docs/model/
    # motorcycle.md); the gap scales with rho C_D A (0.408 vs 0.025 kg/m: 16.3 times).
    bike = ducati_848()
    gaps = []
    for s in (bike, least_drag(bike)):
        (d, radius, _), (d_lin, r_lin, _) = steady(s, math.radians(1.5), 15.0)
        assert r_lin == pytest.approx(radius, rel=1e-3)
        gaps.append(d_lin / d - 1.0)
    ratio = (bike.vehicle.air_density * bike.vehicle.drag_area) / (0.5 * 0.05)
    assert 0.03 < gaps[0] < 0.08
    assert gaps[0] / gaps[1] == pytest.approx(ratio, rel=0.15)


# ---------------------------------------------------------------- labels

def test_every_named_mode_is_present_once_at_every_speed():
    m = modes(SHARP_1971, np.linspace(0.2, 100.0, 500))
    for name in ("weave", "wobble", "capsize"):
        assert m.mode(name, real_pair=True).present.all(), name
    counts = np.array([[np.sum(row == n) for n in ("weave", "wobble", "capsize")]
                       for row in m.labels])
    assert np.all(counts == [2, 2, 1])                 # a conjugate pair each, one real root
    wob = m.mode("wobble")
    assert np.all((wob.frequency_hz > 7.5) & (wob.frequency_hz < 12.0))
    assert np.all(m.mode("weave").frequency_hz < 4.0)


def test_wobble_moves_the_steer_weave_the_whole_machine():
    m = modes(SHARP_1971, [30.0])
    wob = stab.mode_shape(m, "wobble", reference="steer")
    wea = stab.mode_shape(m, "weave", reference="steer")
    share = dict(zip(wob.coordinates, wob.magnitude[0]))
    assert share["steer"] > 5 * share["roll"]          # the front frame shakes about the axis
    share = dict(zip(wea.coordinates, wea.magnitude[0]))
    assert share["roll"] > 0.3 * share["steer"]         # roll and yaw take part in the weave


# ---------------------------------------------------------------- countersteering

def test_countersteering_left_torque_turns_right():
    t = stab.time_grid(3.0, 1e-3)
    r = steer_torque_response(SHARP_1971, 20.0, stab.pulse(t, -10.0, 0.2), t)
    steer, roll, yaw_rate, lateral = r.steer, r.roll, r.yaw_rate, r.y
    early = t <= 0.1
    assert steer[early].min() < -math.radians(0.5)   # the front wheel first turns left...
    assert steer[early].max() <= 0
    late = t >= 1.0
    assert np.all(roll[t >= 0.3] > math.radians(1.0))  # ...the machine leans right...
    assert np.all(yaw_rate[late] > 0)                # ...and then turns right
    assert lateral[t <= 0.5].min() < 0 < lateral[-1]  # the path first drifts left, then right


# ---------------------------------------------------------------- the derivation

def test_committed_code_matches_a_fresh_derivation():
    spec = importlib.util.spec_from_file_location("derive_sharp",
                                                  ROOT / "scripts" / "derive_sharp.py")
    derive = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(derive)
    text = derive.generate(*derive.derive())
    assert text == (ROOT / "motodyn_core" / "_sharp_generated.py").read_text()


# ---------------------------------------------------------------- bad input

def test_runtime_needs_no_sympy():
    code = "import sys, motodyn_core.sharp; print('sympy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("speed", [0.0, -1.0, float("nan"), float("inf"), [5.0, 0.0]])
def test_bad_speed(speed):
    with pytest.raises(ValidationError) as exc:
        state_matrices(SHARP_1971, speed)
    assert exc.value.field == "speed" and exc.value.unit == "m/s"
    assert "(0, inf)" in str(exc.value)


@pytest.mark.parametrize("name, value", [("front_relaxation_length", 0.0),
                                         ("rear_relaxation_length", -0.1),
                                         ("front_cornering_stiffness", -1.0),
                                         ("rear_camber_stiffness", -5.0),
                                         ("front_mass", float("nan")),
                                         ("rear_cg_x", 2.5)])
def test_bad_parameter(name, value):
    with pytest.raises(ValidationError) as exc:
        dataclasses.replace(SHARP_1971, **{name: value})
    assert exc.value.field == f"sharp.{name}"
    assert name in str(exc.value)


@pytest.mark.parametrize("kwargs, field", [({"speed_min": 0.0}, "speed_min"),
                                           ({"speed_max": float("nan")}, "speed_max"),
                                           ({"speed_min": 10.0, "speed_max": 5.0}, "speed_max"),
                                           ({"grid": 3}, "grid")])
def test_bad_critical_speed_range(kwargs, field):
    with pytest.raises(ValidationError) as exc:
        critical_speeds(SHARP_1971, **kwargs)
    assert exc.value.field == field and field in str(exc.value)


def test_no_critical_speed_where_none_in_range():
    c = critical_speeds(SHARP_1971, 0.5, 40.0, grid=100)
    assert c.wobble is None and c.weave == pytest.approx(5.788, abs=1e-3)
    assert critical_speeds(SHARP_1971, 12.0, 40.0, grid=50).capsize is None


def test_response_needs_one_speed():
    t = stab.time_grid(1.0, 0.01)
    with pytest.raises(ValidationError) as exc:
        steer_torque_response(SHARP_1971, [10.0, 20.0], np.zeros_like(t), t)
    assert exc.value.field == "speed"


def test_bad_params_type():
    with pytest.raises(ValidationError):
        state_matrices({"rear_mass": 1.0}, 10.0)


@settings(max_examples=25, deadline=None)
@given(hst.floats(0.5, 80.0))
def test_eigenvalues_are_real_or_conjugate_pairs_and_match_a_loopless_call(u):
    ev = np.sort_complex(eigenvalues(SHARP_1971, u)[0])
    np.testing.assert_allclose(np.sort_complex(ev.conj()), ev, atol=1e-8)
    many = eigenvalues(SHARP_1971, [u, u + 1.0])
    np.testing.assert_allclose(np.sort_complex(many[0]), ev, atol=1e-9)
