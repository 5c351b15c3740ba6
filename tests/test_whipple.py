"""The benchmark bicycle (Meijaard, Papadopoulos, Ruina & Schwab 2007, Proc. R. Soc. A 463)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import stability as stab
from motodyn_core.errors import ValidationError
from motodyn_core.whipple import (BENCHMARK, BenchmarkParameters, canonical_matrices,
                                  critical_speeds, input_matrix, mode_shape, modes, state_matrix,
                                  steady_turn, steady_turn_at_roll, steer_torque_response)

# Appendix A / section 5 of the paper, as printed (14 significant digits)
M_PAPER = [[80.81722, 2.31941332208709], [2.31941332208709, 0.29784188199686]]
C1_PAPER = [[0.0, 33.86641391492494], [-0.85035641456978, 1.68540397397560]]
K0_PAPER = [[-80.95, -2.59951685249872], [-2.59951685249872, -0.80329488458618]]
K2_PAPER = [[0.0, 76.59734589573222], [0.0, 2.65431523794604]]

# Table 2: v, weave real, weave imag, capsize, castering [1/s]
TABLE_2 = [
    (1, 3.52696170990070, 0.80774027519930, -3.13423125066578, -7.11008014637442),
    (2, 2.68234517512745, 1.68066296590675, -3.07158645641514, -8.67387984831735),
    (3, 1.70675605663975, 2.31582447384325, -2.63366137253667, -10.3510146724592),
    (4, 0.41325331521125, 3.07910818603206, -1.42944427361326, -12.1586142657645),
    (5, -0.77534188219585, 4.46486771378823, -0.32286642900409, -14.07838969279822),
    (6, -1.52644486584142, 5.87673060598709, -0.00406690076970, -16.0853712309803),
    (7, -2.13875644258362, 7.19525913329805, 0.10268170574766, -18.15788466125262),
    (8, -2.69348683581097, 8.46037971396931, 0.14327879765713, -20.27940894394569),
    (9, -3.21675402252485, 9.69377351531791, 0.15790184030917, -22.43788559040858),
    (10, -3.72016840437287, 10.90681139476287, 0.16105338653172, -24.62459635017404),
]
V_D, LAMBDA_D = 0.68428307889246, 3.78290405129320
V_W, OMEGA_W = 4.29238253634111, 3.43503384866144
V_C = 6.02426201538837


def test_canonical_matrices_match_the_printed_ones():
    # printed to 14 significant digits: the last printed digit of 80.8 is 1e-14
    M, C1, K0, K2 = canonical_matrices(BENCHMARK)
    for got, want in ((M, M_PAPER), (C1, C1_PAPER), (K0, K0_PAPER), (K2, K2_PAPER)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)


def test_table_2_every_eigenvalue():
    a = state_matrix(BENCHMARK, np.arange(11.0))
    w = np.sort_complex(np.linalg.eigvals(a))
    # v = 0: four real roots +-3.13164324790656, +-5.53094371765393
    np.testing.assert_allclose(w[0], [-5.53094371765393, -3.13164324790656, 3.13164324790656,
                                      5.53094371765393], rtol=0, atol=1e-10)
    for v, re, im, cap, cas in TABLE_2:
        want = np.sort_complex(np.array([re - 1j * im, re + 1j * im, cap, cas]))
        np.testing.assert_allclose(w[v], want, rtol=0, atol=1e-10, err_msg=f"v = {v} m/s")


def test_critical_speeds_match_the_paper():
    cs = critical_speeds(BENCHMARK, 10.0)
    assert abs(cs.weave - V_W) < 1e-10
    assert abs(cs.weave_frequency - OMEGA_W) < 1e-10
    assert abs(cs.capsize - V_C) < 1e-10
    assert abs(cs.weave_birth - V_D) < 1e-8
    assert abs(cs.weave_birth_eigenvalue - LAMBDA_D) < 1e-8


def test_critical_speeds_absent_from_a_short_range():
    cs = critical_speeds(BENCHMARK, 0.5)
    assert (cs.weave_birth, cs.weave, cs.capsize, cs.self_stable) == (None, None, None, None)
    cs = critical_speeds(BENCHMARK, 5.0)
    assert cs.capsize is None and abs(cs.weave - V_W) < 1e-10


def test_self_stable_between_weave_and_capsize_speeds():
    cs = critical_speeds(BENCHMARK)
    assert cs.self_stable == (cs.weave, cs.capsize)
    v = np.linspace(0.0, 10.0, 1001)
    growth = np.linalg.eigvals(state_matrix(BENCHMARK, v)).real.max(axis=1)
    inside = (v > V_W + 1e-9) & (v < V_C - 1e-9)
    assert np.all(growth[inside] < 0) and np.all(growth[~inside] > 0)


def test_hands_free_steady_turn_at_the_capsize_speed():
    M, C1, K0, K2 = canonical_matrices(BENCHMARK)
    k = BENCHMARK.g * K0 + V_C ** 2 * K2
    assert abs(np.linalg.det(k)) < 1e-12 * np.abs(k).max() ** 2
    roll = math.radians(1.0)
    turn = steady_turn_at_roll(BENCHMARK, V_C, roll)
    scale = abs(float(steady_turn_at_roll(BENCHMARK, 5.0, roll).steer_torque))
    assert abs(float(turn.steer_torque)) < 1e-11 * scale
    # the torque needed to hold a lean changes sign at v_c
    sides = steady_turn_at_roll(BENCHMARK, [V_C - 0.5, V_C + 0.5], roll).steer_torque
    assert sides[0] * sides[1] < 0
    with pytest.raises(ValidationError) as e:
        steady_turn(BENCHMARK, V_C, 1.0)
    assert e.value.field == "speed"


def test_steady_turn_solves_both_equations():
    v = np.array([2.0, 5.0, 8.0])
    turn = steady_turn(BENCHMARK, v, 0.7)
    _, _, K0, K2 = canonical_matrices(BENCHMARK)
    for i, vi in enumerate(v):
        f = (BENCHMARK.g * K0 + vi ** 2 * K2) @ [turn.roll[i], turn.steer[i]]
        np.testing.assert_allclose(f, [0.0, 0.7], atol=1e-12)
    again = steady_turn_at_roll(BENCHMARK, v, turn.roll)
    np.testing.assert_allclose(again.steer_torque, 0.7, rtol=1e-12)
    np.testing.assert_allclose(turn.curvature, turn.steer * math.cos(math.pi / 10) / 1.02,
                               rtol=1e-15)
    np.testing.assert_allclose(turn.yaw_rate, v * turn.curvature, rtol=1e-15)
    assert np.shape(steady_turn(BENCHMARK, 5.0, 1.0).roll) == ()


def test_step_response_settles_on_the_steady_turn():
    # at 5 m/s (self-stable) the slowest mode decays as exp(-0.32 t): after 80 s by 1e-11
    t = stab.time_grid(80.0, 0.01)
    r = steer_torque_response(BENCHMARK, 5.0, stab.step(t, 0.5), t)
    turn = steady_turn(BENCHMARK, 5.0, 0.5)
    assert abs(r.roll[-1] - float(turn.roll)) < 1e-9 * abs(float(turn.roll))
    assert abs(r.steer[-1] - float(turn.steer)) < 1e-9 * abs(float(turn.steer))
    assert abs(r.yaw_rate[-1] - float(turn.yaw_rate)) < 1e-9 * abs(float(turn.yaw_rate))


def test_countersteering_after_a_steer_torque_pulse():
    # a torque to the right steers right first; the bicycle then leans and turns left
    t = stab.time_grid(3.0, 0.001)
    r = steer_torque_response(BENCHMARK, 5.0, stab.pulse(t, 1.0, 0.2), t)
    first = t <= 0.05
    assert np.all(r.steer[first][1:] > 0)
    assert r.roll[np.searchsorted(t, 0.5)] < 0
    assert r.y[-1] < 0 and r.yaw[-1] < 0
    np.testing.assert_allclose(r.x, 5.0 * t, rtol=1e-15)


@pytest.mark.parametrize("name", ["weave", "capsize", "castering"])
def test_mode_shapes_are_eigenvectors_of_the_model_with_heading_and_path(name):
    # psi' = (v delta + c delta') cos(lam) / w, y' = v psi: [q, lambda q, psi, y] from the shape
    # must be an eigenvector of the 6-state model with eigenvalue lambda
    v = np.array([2.0, 5.0, 8.0])
    shape = mode_shape(BENCHMARK, modes(BENCHMARK, v), name)
    assert shape.coordinates == ("roll", "steer", "yaw", "lateral")
    z = shape.magnitude * np.exp(1j * shape.phase)
    k = math.cos(BENCHMARK.lam) / BENCHMARK.w
    for i, vi in enumerate(v):
        lam = shape.eigenvalue[i]
        a = np.zeros((6, 6))
        a[:4, :4] = state_matrix(BENCHMARK, vi)
        a[4, 1], a[4, 3], a[5, 4] = vi * k, BENCHMARK.c * k, vi
        x = np.r_[z[i, :2], lam * z[i, :2], z[i, 2:]]
        np.testing.assert_allclose(a @ x, lam * x, atol=1e-9 * np.abs(lam * x).max())
    assert np.all(shape.magnitude[:, 0] == 1.0) and np.all(shape.phase[:, 0] == 0.0)


def test_input_matrix_is_the_inverse_mass_matrix():
    b = input_matrix(BENCHMARK, [1.0, 2.0])
    assert b.shape == (2, 4, 2)
    np.testing.assert_allclose(b[0, 2:] @ np.array(M_PAPER), np.eye(2), atol=1e-12)
    np.testing.assert_array_equal(b[:, :2], 0.0)
    assert state_matrix(BENCHMARK, 3.0).shape == (4, 4)


@pytest.mark.parametrize("speed", [-1.0, math.nan, math.inf, [1.0, -0.1]])
def test_bad_speeds_raise(speed):
    with pytest.raises(ValidationError) as e:
        state_matrix(BENCHMARK, speed)
    assert e.value.field == "speed" and e.value.unit == "m/s"
    with pytest.raises(ValidationError):
        modes(BENCHMARK, speed)


@pytest.mark.parametrize("change, field", [
    ({"mB": 0.0}, "bicycle.mB"), ({"w": 0.0}, "bicycle.w"), ({"rR": -0.3}, "bicycle.rR"),
    ({"lam": math.pi / 2}, "bicycle.lam"), ({"g": math.nan}, "bicycle.g"),
    ({"IBxx": -1.0}, "bicycle.IBxx"), ({"IBzz": 30.0}, "bicycle.IBzz"),
    ({"IRyy": 0.2}, "bicycle.IRyy"),
    ({"IFyy": 0.5}, "bicycle.IFyy"), ({"IHxz": 1.0}, "bicycle.IHxz"), ({"c": "0.08"}, "bicycle.c"),
])
def test_bad_parameters_raise(change, field):
    with pytest.raises(ValidationError) as e:
        dataclasses.replace(BENCHMARK, **change)
    assert e.value.field == field
    assert field.split(".")[1] in str(e.value)


def test_bad_arguments_raise():
    with pytest.raises(ValidationError):
        canonical_matrices({"w": 1.02})
    for bad in (0.0, -1.0, math.inf):
        with pytest.raises(ValidationError) as e:
            critical_speeds(BENCHMARK, bad)
        assert e.value.field == "speed_max"
    with pytest.raises(ValidationError):
        steady_turn(BENCHMARK, 5.0, math.nan)
    t = stab.time_grid(1.0, 0.01)
    with pytest.raises(ValidationError):
        steer_torque_response(BENCHMARK, [5.0, 6.0], stab.step(t, 1.0), t)


def test_parameters_are_frozen_and_keyword_only():
    with pytest.raises(dataclasses.FrozenInstanceError):
        BENCHMARK.w = 1.0
    with pytest.raises(TypeError):
        BenchmarkParameters(1.02)


@settings(max_examples=40, deadline=None)
@given(hst.floats(0.0, 30.0))
def test_eigenvalues_are_closed_under_conjugation(v):
    w = np.linalg.eigvals(state_matrix(BENCHMARK, v))
    np.testing.assert_allclose(np.sort_complex(w), np.sort_complex(np.conj(w)), atol=1e-9)


MASS_FIELDS = [f.name for f in dataclasses.fields(BenchmarkParameters)
               if f.name.startswith(("m", "I"))]


@settings(max_examples=30, deadline=None)
@given(hst.floats(0.05, 20.0), hst.floats(0.0, 12.0))
def test_scaling_every_mass_and_inertia_leaves_the_eigenvalues(k, v):
    scaled = dataclasses.replace(BENCHMARK, **{n: k * getattr(BENCHMARK, n) for n in MASS_FIELDS})
    w0 = np.sort_complex(np.linalg.eigvals(state_matrix(BENCHMARK, v)))
    w1 = np.sort_complex(np.linalg.eigvals(state_matrix(scaled, v)))
    np.testing.assert_allclose(w1, w0, rtol=0, atol=1e-9 * (1 + np.abs(w0).max()))


@settings(max_examples=10, deadline=None)
@given(hst.floats(0.5, 2.0))
def test_critical_speeds_scale_with_the_square_root_of_gravity(a):
    # (A 1) is invariant under g -> a g with v -> sqrt(a) v, t -> t / sqrt(a)
    cs0 = critical_speeds(BENCHMARK, 10.0, grid=500)
    cs1 = critical_speeds(dataclasses.replace(BENCHMARK, g=BENCHMARK.g * a), 10.0 * math.sqrt(a),
                          grid=500)
    assert abs(cs1.weave - math.sqrt(a) * cs0.weave) < 1e-9
    assert abs(cs1.capsize - math.sqrt(a) * cs0.capsize) < 1e-9
