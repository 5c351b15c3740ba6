"""Generic stability tools: mode labels, frequencies, critical speeds, mode shapes, responses."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import stability as stab
from motodyn_core.errors import ValidationError
from motodyn_core.whipple import BENCHMARK, RULES, critical_speeds, modes, state_matrix

from .test_whipple import TABLE_2, V_C, V_D, V_W


def bicycle(v):
    return state_matrix(BENCHMARK, v)


# --------------------------------------------------------------------------- labels

def test_bicycle_labels_match_table_2_at_every_speed():
    md = modes(BENCHMARK, np.arange(11.0))
    # v = 0: the two positive roots are the weave's parents (they merge at v_d)
    at0 = dict(zip(md.eigenvalues[0].real.round(8), md.labels[0]))
    assert at0 == {-5.53094372: "castering", -3.13164325: "capsize",
                   3.13164325: "weave (real pair)", 5.53094372: "weave (real pair)"}
    for v, re, im, cap, cas in TABLE_2:
        assert sorted(md.labels[v]) == ["capsize", "castering", "weave", "weave"]
        assert abs(md.mode("weave").eigenvalue[v] - complex(re, im)) < 1e-10
        assert abs(md.mode("capsize").eigenvalue[v] - cap) < 1e-10
        assert abs(md.mode("castering").eigenvalue[v] - cas) < 1e-10
    assert md.names() == ("weave", "weave (real pair)", "capsize", "castering")


def test_labels_hold_through_the_double_root_at_v_d():
    # speeds crowding the weave's birth, where nearest-neighbour tracking breaks
    offsets = np.concatenate([-np.logspace(-2, -9, 8), [0.0], np.logspace(-9, -2, 8)])
    v = np.sort(np.concatenate([V_D + offsets, np.linspace(0.0, 1.5, 301)]))
    md = modes(BENCHMARK, v)
    weave = md.mode("weave", real_pair=True)
    assert weave.present.all()
    assert np.all(weave.real_pair[v < V_D - 1e-6]) and not np.any(weave.real_pair[v > V_D + 1e-6])
    for name in ("capsize", "castering"):
        track = md.mode(name)
        assert track.present.all() and np.all(track.eigenvalue.imag == 0)
        assert np.all(np.sum(md.labels == name, axis=1) == 1)
        # continuous: no jump to another branch between neighbouring speeds
        slope = np.abs(np.diff(track.real)) / np.maximum(np.diff(v), 1e-300)
        assert slope.max() < 10.0
    # the weave's growth rate is continuous through its birth at the double root 3.78 1/s,
    # with the square-root branch of a double root below v_d (roots 3.78 +- 1.44 sqrt(v_d - v))
    near = np.abs(v - V_D) < 1e-3
    dev = np.abs(weave.real[near] - 3.78290405129320)
    assert np.all(dev < 1.5 * np.sqrt(np.abs(v[near] - V_D)) + 1e-7)
    assert np.all(weave.real[(v > 0.1) & (v < 1.5)] > 3.0)


def test_every_eigenvalue_gets_exactly_one_label():
    v = np.linspace(0.0, 30.0, 601)
    md = modes(BENCHMARK, v)
    assert np.all(md.labels != "")
    for name in ("capsize", "castering"):
        assert np.all(np.sum(md.labels == name, axis=1) == 1)
    pair = np.sum(md.labels == "weave", axis=1)
    parents = np.sum(md.labels == "weave (real pair)", axis=1)
    assert np.all((pair == 2) ^ (parents == 2))


def test_capsize_is_roll_and_castering_steer_dominated():
    # Meijaard et al. 2007, section 6: capsize is mainly lean, castering mainly steer
    md = modes(BENCHMARK, [1.0, 3.0, 5.0, 8.0, 10.0])
    cap = stab.mode_shape(md, "capsize", reference="roll")
    cas = stab.mode_shape(md, "castering", reference="roll")
    assert cap.coordinates == ("roll", "steer")
    assert np.all(cap.magnitude[:, 1] < 0.6) and np.all(cas.magnitude[:, 1] > 40.0)
    assert np.all(np.isin(np.round(cap.phase[:, 1], 12), [0.0, round(math.pi, 12)]))


def oscillator(f_hz, zeta):
    w = 2 * math.pi * f_hz
    return np.array([[0.0, 1.0], [-w * w, -2 * zeta * w]])


ONE = stab.ModeRules(coordinates=(stab.Coordinate(name="x", index=0),),
                     rules=(stab.ModeRule(name="ring", oscillatory=True, band_hz=(0.5, 5.0)),))


def test_frequency_and_damping_of_a_two_state_oscillator():
    md = stab.compute_modes([1.0, 2.0], np.stack([oscillator(1.5, 0.1), oscillator(3.0, 0.7)]),
                            ONE)
    ring = md.mode("ring")
    np.testing.assert_allclose(ring.frequency_hz, [1.5 * math.sqrt(0.99), 3.0 * math.sqrt(0.51)],
                               rtol=1e-13)
    np.testing.assert_allclose(ring.damping_ratio, [0.1, 0.7], rtol=1e-13)
    np.testing.assert_allclose(md.damping_ratio, [[0.1, 0.1], [0.7, 0.7]], rtol=1e-13)
    # outside the band (and overdamped) the roots are not the "ring"
    md = stab.compute_modes([0.0, 1.0], np.stack([oscillator(8.0, 0.1), oscillator(1.0, 2.0)]),
                            ONE)
    assert not md.mode("ring").present.any()
    assert md.labels[0].tolist() == ["other 1", "other 1"]
    assert md.labels[1].tolist() == ["other 2", "other 1"]
    np.testing.assert_allclose(md.damping_ratio[1], [1.0, 1.0])
    np.testing.assert_array_equal(md.frequency_hz[1], [0.0, 0.0])


def test_mode_shape_of_a_known_eigenvector():
    # 2 degrees of freedom, states [q1, q2, q1', q2']: the pair's shape is q2 = 2 exp(i pi/3) q1
    lam = complex(-0.4, 6.0)
    u = np.array([1.0, 2.0 * np.exp(1j * math.pi / 3)])
    vecs = np.column_stack([np.r_[u, lam * u], np.r_[u.conj(), lam.conjugate() * u.conj()],
                            [1.0, -1.0, -2.0, 2.0], [0.0, 1.0, 0.0, -5.0]])
    a = (vecs @ np.diag([lam, lam.conjugate(), -2.0, -5.0]) @ np.linalg.inv(vecs)).real
    rules = stab.ModeRules(
        coordinates=(stab.Coordinate(name="q1", index=0), stab.Coordinate(name="q2", index=1),
                     stab.Coordinate(name="q2 from rate", index=3, rate=True)),
        rules=(stab.ModeRule(name="pair", oscillatory=True),))
    shape = stab.mode_shape(stab.compute_modes([1.0], a, rules), "pair", reference="q1")
    np.testing.assert_allclose(shape.magnitude[0], [1.0, 2.0, 2.0], rtol=1e-12)
    np.testing.assert_allclose(shape.phase[0], [0.0, math.pi / 3, math.pi / 3], atol=1e-12)
    largest = stab.mode_shape(stab.compute_modes([1.0], a, rules), "pair")
    assert largest.reference[0] in ("q2", "q2 from rate")
    np.testing.assert_allclose(largest.magnitude[0], [0.5, 1.0, 1.0], rtol=1e-12)


# ------------------------------------------------------------------ critical speeds

def test_generic_critical_speeds_reproduce_the_bicycle():
    grid = np.linspace(0.0, 10.0, 201)
    assert abs(stab.critical_speed(bicycle, RULES, "weave", grid, becomes="stable") - V_W) < 1e-10
    assert abs(stab.critical_speed(bicycle, RULES, "capsize", grid, becomes="unstable")
               - V_C) < 1e-10
    crossings = stab.critical_speeds_of(bicycle, RULES, "weave", grid)
    assert [c.becomes for c in crossings] == ["stable"]
    assert abs(crossings[0].eigenvalue.imag - 3.43503384866144) < 1e-9
    # agrees with the Routh-Hurwitz / determinant route
    cs = critical_speeds(BENCHMARK)
    assert abs(crossings[0].speed - cs.weave) < 1e-11


def test_no_crossing_in_range_gives_none():
    grid = np.linspace(0.0, 4.0, 81)
    assert stab.critical_speed(bicycle, RULES, "weave", grid, becomes="stable") is None
    assert stab.critical_speed(bicycle, RULES, "capsize", grid, becomes="unstable") is None
    assert stab.critical_speed(bicycle, RULES, "castering", np.linspace(0, 30, 61),
                               becomes="unstable") is None


# ------------------------------------------------------------------------ responses

def test_first_order_step_and_pulse_against_closed_form():
    a, b, amp, T = 2.5, 1.5, 0.8, 0.4
    t = stab.time_grid(3.0, 0.001)
    step = stab.response([[-a]], [[b]], stab.step(t, amp), t).states[:, 0]
    np.testing.assert_allclose(step, amp * b / a * (1 - np.exp(-a * t)), rtol=0, atol=1e-12)
    pulse = stab.response([[-a]], [[b]], stab.pulse(t, amp, T), t).states[:, 0]
    on = amp * b / a * (1 - np.exp(-a * np.minimum(t, T)))
    want = np.where(t <= T, on, on * np.exp(-a * (t - T)))
    np.testing.assert_allclose(pulse, want, rtol=0, atol=1e-12)


def test_second_order_step_and_doublet_against_closed_form():
    f, zeta, amp, T = 1.2, 0.15, 2.0, 0.25
    wn = 2 * math.pi * f
    wd = wn * math.sqrt(1 - zeta ** 2)
    t = stab.time_grid(5.0, 0.001)

    def unit_step(t):
        t = np.maximum(t, 0.0)
        return (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t)
                                              + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))) \
            / wn ** 2

    b = np.array([[0.0], [1.0]])
    x = stab.response(oscillator(f, zeta), b, stab.step(t, amp, start=0.5), t).states[:, 0]
    np.testing.assert_allclose(x, amp * unit_step(t - 0.5), rtol=0, atol=1e-12)
    x = stab.response(oscillator(f, zeta), b, stab.doublet(t, amp, T, start=1.0), t).states[:, 0]
    want = amp * (unit_step(t - 1.0) - 2 * unit_step(t - 1.0 - T) + unit_step(t - 1.0 - 2 * T))
    np.testing.assert_allclose(x, want, rtol=0, atol=1e-12)


def test_free_decay_from_an_initial_state():
    t = stab.time_grid(2.0, 0.01)
    a = oscillator(2.0, 0.0)
    r = stab.response(a, [[0.0], [1.0]], np.zeros(t.size), t, initial=[0.3, 0.0])
    np.testing.assert_allclose(r.states[:, 0], 0.3 * np.cos(4 * math.pi * t), atol=1e-12)
    assert r.inputs.shape == (t.size, 1)


def _stable_system(seed, k, m):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((k, k))
    a -= (np.abs(np.linalg.eigvals(a).real).max() + 0.5) * np.eye(k)
    return a, rng.standard_normal((k, m))


@settings(max_examples=30, deadline=None)
@given(hst.integers(0, 10_000), hst.floats(-5.0, 5.0), hst.floats(0.01, 1.0),
       hst.floats(0.0, 1.0))
def test_response_is_linear_and_superposes(seed, amp, duration, start):
    a, b = _stable_system(seed, 3, 2)
    t = stab.time_grid(2.0, 0.005)
    u1 = np.column_stack([stab.pulse(t, amp, duration, start=start), stab.step(t, 1.0)])
    u2 = np.column_stack([stab.doublet(t, 1.0, duration), np.sin(7 * t)])
    r1 = stab.response(a, b, u1, t).states
    r2 = stab.response(a, b, u2, t).states
    scale = 1 + np.abs(r1).max() + np.abs(r2).max()
    np.testing.assert_allclose(stab.response(a, b, 2 * u1, t).states, 2 * r1, atol=1e-12 * scale)
    np.testing.assert_allclose(stab.response(a, b, u1 + u2, t).states, r1 + r2,
                               atol=1e-12 * scale)


@settings(max_examples=20, deadline=None)
@given(hst.integers(0, 10_000))
def test_scan_matches_the_step_by_step_recurrence(seed):
    from scipy.linalg import expm
    a, b = _stable_system(seed, 4, 1)
    t = stab.time_grid(1.0, 0.01)
    u = np.cos(3 * t)
    got = stab.response(a, b, u, t).states
    phi = expm(np.block([[a, b], [np.zeros((1, 5))]]) * 0.01)
    x, want = np.zeros(4), []
    for ui in u:
        want.append(x)
        x = phi[:4, :4] @ x + phi[:4, 4] * ui
    np.testing.assert_allclose(got, np.array(want), atol=1e-12)


# ------------------------------------------------------------------------ an 8-state model

RULES8 = stab.ModeRules(
    coordinates=(stab.Coordinate(name="lateral", index=0, rate=True, scale=1.4, unit="m"),
                 stab.Coordinate(name="yaw", index=1, rate=True),
                 stab.Coordinate(name="roll", index=3), stab.Coordinate(name="steer", index=5)),
    rules=(stab.ModeRule(name="wobble", oscillatory=True, band_hz=(4.0, 15.0), prefer="steer"),
           stab.ModeRule(name="weave", oscillatory=True, band_hz=(0.0, 5.0),
                         real_pair="least stable"),
           stab.ModeRule(name="capsize", oscillatory=False, dominant=("roll",))),
    other="tyre lag")


@settings(max_examples=25, deadline=None)
@given(hst.integers(0, 10_000))
def test_labels_are_unique_and_pairs_share_them(seed):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((20, 8, 8)) * 3 - 4 * np.eye(8)
    md = stab.compute_modes(np.linspace(1, 20, 20), a, RULES8)
    w = md.eigenvalues
    assert np.all(md.labels != "")
    for i in range(20):
        for lab in set(md.labels[i]):
            sel = md.labels[i] == lab
            members = w[i, sel]
            if lab.endswith("(real pair)"):
                assert members.size == 2 and np.all(members.imag == 0)
            else:
                # one real root or one conjugate pair
                assert members.size in (1, 2)
                if members.size == 2:
                    assert members[0] == members[1].conjugate() and members[0].imag != 0
        wob = md.mode("wobble")
        if wob.present[i]:
            f = wob.frequency_hz[i]
            assert 4.0 <= f <= 15.0
    # representative eigenvalue of a present mode sits in its column
    wob = md.mode("wobble")
    rows = np.nonzero(wob.present)[0]
    np.testing.assert_array_equal(w[rows, wob.column[rows]], wob.eigenvalue[rows])
    assert np.all(np.isnan(wob.eigenvalue[~wob.present].real))


# ------------------------------------------------------------------------ bad input

def test_bad_input_raises():
    a = np.stack([oscillator(1.0, 0.1)] * 3)
    with pytest.raises(ValidationError) as e:
        stab.compute_modes([1.0, -2.0, 3.0], a, ONE)
    assert e.value.field == "speeds" and e.value.unit == "m/s"
    for bad in (math.nan, math.inf):
        with pytest.raises(ValidationError):
            stab.compute_modes([1.0, bad, 3.0], a, ONE)
    with pytest.raises(ValidationError):
        stab.compute_modes([1.0, 2.0], a, ONE)
    with pytest.raises(ValidationError):
        stab.compute_modes([1.0], np.ones((1, 2, 3)), ONE)
    with pytest.raises(ValidationError):
        stab.compute_modes([1.0], np.full((1, 2, 2), np.nan), ONE)
    with pytest.raises(ValidationError) as e:
        stab.compute_modes([1.0], np.zeros((1, 2, 2)), RULES8)
    assert e.value.field == "coordinate.index"
    with pytest.raises(ValidationError):
        stab.compute_modes([1.0], a[:1], {"rules": ()})
    md = stab.compute_modes([1.0], a[:1], ONE)
    with pytest.raises(ValidationError):
        md.mode("wobble")
    with pytest.raises(ValidationError):
        stab.mode_shape(md, "ring", reference="steer")


def test_bad_rules_raise():
    x = stab.Coordinate(name="x", index=0)
    with pytest.raises(ValidationError):
        stab.Coordinate(name="x", index=-1)
    with pytest.raises(ValidationError):
        stab.Coordinate(name="x", index=0, scale=0.0)
    with pytest.raises(ValidationError):
        stab.ModeRule(name="m", oscillatory=True, band_hz=(5.0, 1.0))
    with pytest.raises(ValidationError):
        stab.ModeRule(name="m", oscillatory=False, real_pair="least stable")
    with pytest.raises(ValidationError):
        stab.ModeRules(coordinates=(x,), rules=(stab.ModeRule(name="m", oscillatory=True,
                                                              prefer="quickest"),))
    with pytest.raises(ValidationError):
        stab.ModeRules(coordinates=(x,), rules=(stab.ModeRule(name="m", oscillatory=True,
                                                              dominant=("roll",)),))
    with pytest.raises(ValidationError):
        stab.ModeRules(coordinates=(x, x), rules=())
    m = stab.ModeRule(name="m", oscillatory=True)
    with pytest.raises(ValidationError):
        stab.ModeRules(coordinates=(x,), rules=(m, m))


def test_bad_response_and_critical_speed_input_raises():
    a, b = oscillator(1.0, 0.1), [[0.0], [1.0]]
    t = stab.time_grid(1.0, 0.01)
    with pytest.raises(ValidationError) as e:
        stab.response(a, b, np.zeros(t.size), t ** 2)
    assert e.value.field == "time"
    with pytest.raises(ValidationError):
        stab.response(a, b, np.zeros(t.size - 1), t)
    with pytest.raises(ValidationError):
        stab.response(a, [[0.0, 1.0]], np.zeros(t.size), t)
    with pytest.raises(ValidationError):
        stab.response(a, b, np.full(t.size, np.nan), t)
    with pytest.raises(ValidationError):
        stab.response(a, b, np.zeros(t.size), t, initial=[1.0])
    for bad in ((0.0, 0.01), (1.0, -0.01), (math.nan, 0.01)):
        with pytest.raises(ValidationError):
            stab.time_grid(*bad)
    with pytest.raises(ValidationError):
        stab.pulse(t, 1.0, -0.1)
    with pytest.raises(ValidationError):
        stab.step(t, math.inf)
    with pytest.raises(ValidationError):
        stab.critical_speed(bicycle, RULES, "weave", [0.0, 2.0, 1.0], becomes="stable")
    with pytest.raises(ValidationError):
        stab.critical_speed(bicycle, RULES, "weave", [0.0, 10.0], becomes="stabler")


def test_every_public_function_documents_its_arguments():
    import inspect
    from motodyn_core import whipple
    missing = []
    for mod in (stab, whipple):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj):
                doc = inspect.getdoc(obj) or ""
                assert "Returns" in doc, f"{mod.__name__}.{name} documents no return value"
                missing += [f"{mod.__name__}.{name}({p})" for p in inspect.signature(obj).parameters
                            if p not in doc]
    assert not missing, missing
