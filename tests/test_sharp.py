"""Sharp's 1971 motorcycle (issue 12; docs/model/motorcycle.md)."""

import dataclasses
import importlib.util
import math
import pathlib

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst
from scipy.linalg import expm
from scipy.optimize import brentq

from motodyn_core import ducati_848
from motodyn_core.errors import ValidationError
from motodyn_core.sharp import SHARP_1971, STATES, SharpParameters, from_setup, state_matrices

ROOT = pathlib.Path(__file__).resolve().parents[1]
LB, FT = 4.4482216, 0.3048


def eigenvalues(params, speeds):
    A, _ = state_matrices(params, np.atleast_1d(np.asarray(speeds, dtype=float)))
    return np.linalg.eigvals(A)


# Mode pickers for Sharp's machine in 1-70 m/s (checked against the eigenvectors in the
# docs): wobble is the oscillation nearest 53 rad/s, weave the slowest oscillation, capsize
# the real root nearest zero.
def wobble(params, u):
    ev = eigenvalues(params, u)[0]
    ev = ev[ev.imag > 1e-6]
    return ev[np.argmin(np.abs(ev.imag - 53.0))]


def weave(params, u):
    ev = eigenvalues(params, u)[0]
    ev = ev[ev.imag > 1e-6]
    return ev[np.argmin(ev.imag)]


def capsize(params, u):
    ev = eigenvalues(params, u)[0]
    ev = ev[np.abs(ev.imag) < 1e-9]
    return ev[np.argmin(np.abs(ev.real))].real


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
    p = SHARP_1971
    return dict(weave=brentq(lambda u: weave(p, u).real, 3.0, 8.0),
                capsize=brentq(lambda u: capsize(p, u), 8.0, 14.0),
                wobble=brentq(lambda u: wobble(p, u).real, 30.0, 70.0))


def test_weave_unstable_at_walking_pace_and_stable_from_about_6_ms(critical):
    assert weave(SHARP_1971, 1.5).real > 1.0
    # Sharp: stable from about 6 m/s; MotorcycleLib's rigid-wheel model: 6.1 m/s. Tyre
    # compliance and relaxation shift it by a few tenths; +-0.6 m/s holds both.
    assert critical["weave"] == pytest.approx(6.0, abs=0.6)
    assert all(weave(SHARP_1971, u).real < 0 for u in (8, 20, 40, 60))


def test_capsize_mildly_divergent_from_about_10_ms(critical):
    # Sharp: about 10 m/s; MotorcycleLib: 10.3 m/s.
    assert critical["capsize"] == pytest.approx(10.2, abs=0.5)
    for u in (15, 30, 50):
        assert 0 < capsize(SHARP_1971, u) < 0.2        # mild: time to double above 3 s


def test_wobble_near_55_rads_losing_damping_unstable_near_50_ms(critical):
    freq = np.array([wobble(SHARP_1971, u).imag for u in (5, 10, 20, 30, 40, 50)])
    assert np.all((freq > 50) & (freq < 57))           # about 8.8 Hz, near-constant
    decay = np.array([wobble(SHARP_1971, u).real for u in (15, 20, 30, 40, 45)])
    assert np.all(np.diff(decay) > 0)                  # loses damping as speed rises
    # Sharp: unstable "somewhere above 50 m/s"; the crossing is shallow (real part
    # +0.1/s per m/s), so +-5 m/s.
    assert critical["wobble"] == pytest.approx(50.0, abs=5.0)


def test_steering_damper_moves_wobble_speed_up():
    stiff = dataclasses.replace(SHARP_1971, steering_damping=2 * SHARP_1971.steering_damping)
    assert wobble(stiff, 50.0).real < wobble(SHARP_1971, 50.0).real - 1.0


# ---------------------------------------------------------------- countersteering

def simulate(params, u, torque, duration, t_end=3.0, dt=1e-3):
    """States plus heading and lateral position under a torque pulse (exact ZOH)."""
    A, B = state_matrices(params, u)
    Aa = np.zeros((11, 11))
    Aa[:8, :8], Aa[:8, 10] = A, B[:, 0]
    Aa[8, 1] = 1.0                                   # heading' = yaw rate
    Aa[9, 0], Aa[9, 8] = 1.0, u                      # lateral' = v + u heading
    step = expm(Aa * dt)
    n = int(round(t_end / dt))
    x = np.zeros((n + 1, 11))
    for k in range(n):
        x[k, 10] = torque if k * dt < duration else 0.0
        x[k + 1] = step @ x[k]
    return np.arange(n + 1) * dt, x


def test_countersteering_left_torque_turns_right():
    t, x = simulate(SHARP_1971, 20.0, -10.0, 0.2)
    steer, roll, yaw_rate, lateral = x[:, 5], x[:, 3], x[:, 1], x[:, 9]
    early = t <= 0.1
    assert steer[early].min() < -math.radians(0.5)   # the front wheel first turns left...
    assert steer[early].max() <= 0
    late = t >= 1.0
    assert np.all(roll[t >= 0.3] > math.radians(1.0))  # ...the machine leans right...
    assert np.all(yaw_rate[late] > 0)                # ...and then turns right
    assert lateral[t <= 0.5].min() < 0 < lateral[-1]  # the path first drifts left, then right


# ---------------------------------------------------------------- the derivation

def test_committed_code_matches_a_fresh_derivation():
    spec = importlib.util.spec_from_file_location("derive_sharp", ROOT / "scripts" / "derive_sharp.py")
    derive = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(derive)
    text = derive.generate(*derive.derive())
    assert text == (ROOT / "motodyn_core" / "_sharp_generated.py").read_text()


# ---------------------------------------------------------------- bad input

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
