"""Rectilinear motion (thesis 1.2-1.8; docs/model/rectilinear.md).

The checks here are independent of the production code: Table 1 transcribed from the thesis,
the thesis's own equilibrium equations (Table 3), scipy's solve_ivp on a force law written out
below, energy balances, grid convergence, and the invariants a rigid machine must satisfy.
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
import hypothesis.strategies as hst
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from motodyn_core import CV, RPM, ValidationError, ducati_848, mass_properties
from motodyn_core import acceleration_corrected
from motodyn_core.driveline import power_curve_end
from motodyn_core.rectilinear import (AccelerationOptions, compute_metrics, engine_power, simulate,
                                      simulate_corrected, simulate_corrected_batch, simulate_published,
                                      traction_threshold, wheelie_threshold)
from motodyn_core.units import HP, KMH, MPH, QUARTER_MILE

SETUP = ducati_848()
G = 9.8
MG = 260 * G                   # Table 5's machine: the published variant
MP = mass_properties(SETUP)    # the consistent machine: the corrected variant
MG_C = MP.mass * G
K_DRAG = 0.5 * 1.167 * 0.35    # Table 5: 1/2 rho C_D A [kg/m]
GEARS = [(37, 15), (30, 17), (28, 20), (26, 22), (24, 23), (23, 24)]   # Figure 12


def table1_cv(rpm):
    """Thesis Table 1, transcribed: three pieces, the last continued above 11000 rpm to zero. [CV]"""
    rpm = np.asarray(rpm, dtype=float)
    return np.where(rpm < 5000, 10 + 0.008 * rpm,
                    np.where(rpm < 10000, -40 + 0.018 * rpm, np.maximum(340 - 0.02 * rpm, 0.0)))


def ratio(gear, r):
    """omega / V by hand from Figure 12 and Table 2. [rad/m]"""
    a, b = GEARS[gear - 1]
    return a / b * 1.84 * 39 / 15 / r


def first_zero(accel, v_lo, v_hi, n=200_001):
    """First sign change of accel on a fine grid, polished by Brent: independent of the code's search."""
    v = np.linspace(v_lo, v_hi, n)
    a = accel(v)
    j = int(np.argmax(a <= 0))
    assert a[j] <= 0 < a[0]
    return brentq(accel, v[j - 1], v[j], xtol=1e-13)


@pytest.fixture(scope="module")
def pub():
    return {g: simulate_published(SETUP, g) for g in (2, 4)}


@pytest.fixture(scope="module")
def corr():
    return simulate_corrected(SETUP)


def t95(run):
    return float(run.time[np.argmax(run.speed >= 0.95 * run.speed.max())])


def with_engine(setup, rpm, cv, rev_rpm=None):
    eng = dataclasses.replace(setup.engine, speeds=tuple(x * RPM for x in rpm),
                              powers=tuple(p * CV for p in cv),
                              rev_limit=(rev_rpm or rpm[-1]) * RPM)
    return dataclasses.replace(setup, engine=eng)


def with_gravity(setup, g):
    return dataclasses.replace(setup, vehicle=dataclasses.replace(setup.vehicle, gravity=g))


# ---------------------------------------------------------------- the power curve

def test_table_1_power_curve_in_cv():
    rpm = np.array([0, 2500, 5000, 7500, 10000, 10500, 11000, 14300, 17000, 20000])
    cv = engine_power(SETUP.engine, rpm * RPM) / CV
    # Table 1's pieces; above 11000 rpm the last continues (MODEL.md 2), down to zero at 17000.
    assert cv == pytest.approx([10, 30, 50, 95, 140, 130, 120, 340 - 0.02 * 14300, 0, 0], abs=1e-9)
    assert power_curve_end(SETUP.engine) / RPM == pytest.approx(17000)


def test_below_the_first_breakpoint_the_torque_there_is_held():
    s = with_engine(SETUP, [2000, 11000], [20, 120])
    assert engine_power(s.engine, np.array([0, 500, 1000]) * RPM) / CV == pytest.approx([0, 5, 10])


def test_curve_ending_below_the_rev_limit_is_rejected():
    """Issue 14, 3: '0:10, 5000:50' with an 11000 rpm limit was silently extended to 235 km/h."""
    with pytest.raises(ValidationError, match="curve ends at 5000 rpm, below the rev limit 11000 rpm") as e:
        with_engine(SETUP, [0, 5000], [10, 50], rev_rpm=11000)
    assert e.value.field == "engine.rev_limit"
    assert with_engine(SETUP, [0, 5000], [10, 50], rev_rpm=5000).engine.rev_limit == pytest.approx(5000 * RPM)


def test_two_point_rising_curve_is_refused_not_extrapolated():
    """Issue 14, 2: a rising two-point curve reached 2196 km/h at 217,572 rpm in the published model."""
    s = with_engine(SETUP, [0, 11000], [10, 140])
    with pytest.raises(ValidationError, match="last piece does not fall") as e:
        simulate_published(s, 1)
    assert e.value.field == "engine.powers"
    with pytest.raises(ValidationError, match="keep the rev limiter on"):
        simulate_corrected(s, AccelerationOptions(rev_limiter=False, shifting=False))
    # With the limiter the corrected model never leaves the curve: it holds 11000 rpm.
    run = simulate_corrected(s, AccelerationOptions(shifting=False))
    assert run.engine_speed.max() / RPM == pytest.approx(11000, rel=1e-9)


def test_rising_last_point_is_refused_or_agrees_with_the_run():
    """Issue 14, 2: with a rising last point (160 CV at 11000 rpm) the run reached 349 km/h while
    top_speed said 289: every gear would continue that piece upward, so each is refused. A
    rising curve whose sixth gear settles below its last breakpoint is run, and its top speed is
    the run's asymptote."""
    s = with_engine(SETUP, [0, 5000, 10000, 11000], [10, 50, 140, 160])
    for gear in range(1, 7):
        with pytest.raises(ValidationError, match=f"would run gear {gear} above"):
            simulate_published(s, gear)
    s = with_engine(SETUP, [0, 5000, 9000, 11000], [10, 50, 100, 110])
    run = simulate_published(s, 6, duration=200)
    assert run.top_speed_engine_speed < 11000 * RPM
    assert run.speed.max() <= run.top_speed * (1 + 1e-9)
    assert run.speed[-1] == pytest.approx(run.top_speed, rel=1e-6)


def published_power(rpm, cv):
    """The stated rule (docs/model/rectilinear.md 2.2) written out: linear inside, the first
    breakpoint's torque held below it, the last piece continued above it and never negative. [W]"""
    x, y = np.asarray(rpm, float) * RPM, np.asarray(cv, float) * CV
    slope = (y[-1] - y[-2]) / (x[-1] - x[-2])

    def power(w):
        w = np.asarray(w, dtype=float)
        inside = np.interp(w, x, y)
        below = y[0] * w / x[0] if x[0] > 0 else inside
        above = y[-1] + slope * (w - x[-1])
        return np.maximum(np.where(w > x[-1], above, np.where(w < x[0], below, inside)), 0)
    return power


@hst.composite
def curves(draw):
    """Power curves of 2 to 6 breakpoints with any shape: dips, plateaus, rising or falling ends.
    At least 10 CV, so that every equilibrium is approached to 1e-3 within the runs' 600 s (a
    1 CV engine slipping its clutch settles near 3 m/s with a time constant of 200 s)."""
    n = draw(hst.integers(2, 6))
    rpm = sorted(draw(hst.sets(hst.integers(0, 14000), min_size=n, max_size=n)))
    assume(rpm[-1] >= 3000)
    return rpm, draw(hst.lists(hst.floats(10.0, 250.0), min_size=n, max_size=n))


@settings(max_examples=30, deadline=None)
@given(curves(), hst.integers(1, 6))
def test_published_reports_agree_with_the_run_on_any_curve(curve, gear):
    """Every reported figure agrees with the run: the top speed is the first zero of the
    acceleration (checked on a fine grid), the run approaches it and never passes it; a run
    that would need a last piece that does not fall is refused, and only then."""
    rpm, cv = curve
    s = with_engine(SETUP, rpm, cv)
    r = ratio(gear, 0.316)
    power = published_power(rpm, cv)

    def accel(v):
        return (power(v * r) / v - K_DRAG * v ** 2 - 0.02 * MG) / 260

    try:
        run = simulate_published(s, gear, duration=600, time_step=0.05)
    except ValidationError as exc:
        assert exc.field == "engine.powers"
        v_last = rpm[-1] * RPM / r
        assert cv[-1] >= cv[-2] and np.all(accel(np.linspace(0.01, v_last, 100_001)) > 0)
        return
    top = run.top_speed
    assert accel(top) == pytest.approx(0, abs=1e-6)
    assert np.all(accel(np.linspace(0.01, top * (1 - 1e-7), 100_001)) > 0)
    assert run.top_speed_engine_speed <= max(power_curve_end(s.engine), rpm[-1] * RPM) * (1 + 1e-12)
    m = compute_metrics(run)
    assert m.max_speed <= top * (1 + 1e-9)
    assert run.speed[-1] == pytest.approx(top, rel=1e-3)


@settings(max_examples=30, deadline=None)
@given(curves(), hst.booleans(), hst.booleans(), hst.integers(1, 3))
def test_corrected_reports_agree_with_the_run_on_any_curve(curve, limiter, shifting, start):
    rpm, cv = curve
    s = with_engine(SETUP, rpm, cv)
    opts = AccelerationOptions(rev_limiter=limiter, shifting=shifting, start_gear=start, duration=600,
                               time_step=0.05, launch_speed=max(0.7 * rpm[-1], 500) * RPM,
                               clutch_launch=rpm[-1] > 800)
    try:
        run = simulate_corrected(s, opts)
    except ValidationError as exc:
        assert not limiter and cv[-1] >= cv[-2] and exc.field == "engine.powers"
        return
    m = compute_metrics(run)
    assert m.max_speed <= m.top_speed * (1 + 1e-9)
    if limiter:
        assert run.engine_speed.max() <= s.engine.rev_limit * (1 + 1e-9)
    if m.top_speed_limit == "drag_equilibrium" or limiter:
        assert run.speed[-1] == pytest.approx(m.top_speed, rel=1e-3)
    assert np.all(run.rear_load <= MG_C * (1 + 1e-12))


# ---------------------------------------------------------------- thesis figures (published)

def test_road_speed_at_10000_rpm_by_hand():
    # V = 10000 rpm * 2 pi / 60 * r / (gear * 1.84 * 39/15), r = 0.316 m (Table 2 and 5).
    w = 10000 * 2 * math.pi / 60
    for gear, (a, b) in enumerate(GEARS, 1):
        assert SETUP.transmission.overall_ratio(gear) == pytest.approx(a / b * 1.84 * 2.6)
    assert w / ratio(6, 0.316) / KMH == pytest.approx(259.84, abs=0.01)


def test_wheelie_threshold_table_4():
    # S > m g (b + 0.01 h) / h with Table 5's numbers.
    pub = wheelie_threshold(SETUP, consistent_loads=False, variant="published")
    assert pub == pytest.approx(MG * (0.48 + 0.00461) / 0.461)
    assert pub == pytest.approx(2678.5, abs=0.1)
    # The consistent machine: 248.2 kg, centre 0.598 m high, 0.583 m ahead (docs/MODEL.md 7.1).
    assert wheelie_threshold(SETUP) == pytest.approx(248.2 * G * (0.58347 + 0.02 * 0.59818) / 0.59818,
                                                     rel=1e-4)


def test_traction_threshold_never_uses_a_rear_load_above_the_weight():
    """Issue 14, 2: with mu = 1.2 the load-transfer formula gave N_r = 2737 N > m g = 2548 N."""
    n_r0 = MG * (1.414 - 0.480 - 0.02 * 0.461) / 1.414
    lin = 1.2 * n_r0 / (1 - 1.2 * 0.461 / 1.414)
    assert lin / 1.2 == pytest.approx(2737.4, abs=0.1) and lin / 1.2 > MG    # the old N_r
    assert traction_threshold(SETUP, 1.2, variant="published") == pytest.approx(1.2 * MG)   # mu m g
    # Where the front stays down the load-transfer value holds (mu = 0.8: N_r = 2255 N < m g).
    low = 0.8 * n_r0 / (1 - 0.8 * 0.461 / 1.414)
    assert traction_threshold(SETUP, 0.8, variant="published") == pytest.approx(low)
    assert low / 0.8 < MG
    # mu h / p >= 1 used to give an unlimited thrust; the rear tyre still carries only m g.
    assert traction_threshold(SETUP, 1.414 / 0.461, variant="published") == pytest.approx(1.414 / 0.461 * MG)


def test_outputs_finite_from_the_singular_start(pub):
    for run in pub.values():
        for name in ("speed", "acceleration", "drag", "engine_force", "front_load", "rear_load",
                     "engine_speed"):
            assert np.all(np.isfinite(getattr(run, name))), name
        assert run.time[0] == 0 and run.time[-1] == pytest.approx(30.0) and run.time.size == 3001
        assert run.speed[0] == pytest.approx(0.01)


def test_acceleration_near_zero_after_20_s_in_4th(pub):
    run = pub[4]
    a = run.acceleration
    assert a[run.time >= 20].max() < 0.3
    assert a[run.time >= 20].max() < 0.05 * a[run.time >= 1].max()


def test_wheelie_at_the_start(pub):
    for run in pub.values():
        early = run.time < 0.2
        assert run.front_load[early].min() < 0
        assert run.front_load[run.time > 5].min() > 0
        assert compute_metrics(run).wheelie_time > 0


def test_second_gear_lower_top_speed_in_about_half_the_time(pub):
    v2, v4 = pub[2].speed.max(), pub[4].speed.max()
    assert v2 < v4
    assert 0.4 < t95(pub[2]) / t95(pub[4]) < 0.65
    # MODEL.md 2: second gear settles near 14300 rpm (the last piece continued).
    assert pub[2].engine_speed[-1] / RPM == pytest.approx(14300, rel=0.01)


@pytest.mark.parametrize("gear", [2, 4])
def test_published_top_speed_is_the_equilibrium_of_table_1(pub, gear):
    """Replaces 'engine force exceeds drag by the rolling resistance', which restated the code:
    the terminal speed found from Table 1 transcribed and Table 5's constants by Brent's method."""
    r = ratio(gear, 0.316)
    top = first_zero(lambda v: table1_cv(v * r / RPM) * CV / v - K_DRAG * v ** 2 - 0.02 * MG, 0.01, 120)
    run = pub[gear]
    assert run.top_speed == pytest.approx(top, rel=1e-10)
    assert run.top_speed_engine_speed == pytest.approx(top * r, rel=1e-10)
    assert run.speed[-1] <= top and run.speed[-1] == pytest.approx(top, rel=2e-3 if gear == 4 else 2e-5)


def test_loads_satisfy_table_3_moment_balance(pub, corr):
    """Replaces 'loads sum to the weight' (which held because the code sets N_r = m g - N_f): the
    thesis's moment balance about the centre of gravity (Table 3, b from the rear contact),
    S h - 0.01 N_r h - N_r b + N_f (p - b) - 0.01 N_f h = 0, on the reported series."""
    for run in pub.values():
        nf, nr, s = run.front_load, run.rear_load, run.engine_force
        moment = s * 0.461 - 0.01 * nr * 0.461 - nr * 0.480 + nf * (1.414 - 0.480) - 0.01 * nf * 0.461
        assert np.max(np.abs(moment)) < 1e-9 * np.max(np.abs(s * 0.461))
    # Corrected, consistent loads: the rolling resistance f_w m g acts at the ground (arm h).
    nf, nr, s = corr.front_load, corr.rear_load, corr.engine_force
    b, h = MP.cg_from_rear, MP.cg_height
    moment = s * h - 0.02 * MG_C * h - nr * b + nf * (1.414 - b)
    assert np.max(np.abs(moment)) < 1e-9 * MG_C


def test_energy_balance_over_a_published_run():
    """Replaces 'the motion equation holds' (the code's forces against the code's forces): the
    engine's work from Table 1 along the integrated speed equals the kinetic energy gained plus
    the work of drag and rolling resistance."""
    run = simulate_published(SETUP, 4, duration=20, time_step=0.001)
    t, v = run.time, run.speed
    trap = lambda y: float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))   # noqa: E731
    engine = trap(table1_cv(v * ratio(4, 0.316) / RPM) * CV)
    losses = trap(K_DRAG * v ** 3) + trap(0.02 * MG * v)
    kinetic = 0.5 * 260 * (v[-1] ** 2 - v[0] ** 2)
    assert kinetic + losses == pytest.approx(engine, rel=2e-5)


def test_within_graphic_m_axes_after_the_first_instants(pub):
    axes = {"speed": (0, 300 * KMH), "acceleration": (0, 15), "drag": (0, 1000),
            "engine_force": (0, 3000), "front_load": (-300, 700), "rear_load": (1000, 3000)}
    for run in pub.values():
        late = run.time >= 1.0
        for name, (lo, hi) in axes.items():
            x = getattr(run, name)[late]
            assert lo <= x.min() and x.max() <= hi * 1.003, name   # 4th's drag touches 1000 N


def test_published_converged_under_halved_tolerance():
    for gear in (2, 4):
        a = simulate_published(SETUP, gear, rtol=1e-9, atol=1e-9)
        b = simulate_published(SETUP, gear, rtol=5e-10, atol=5e-10)
        assert abs(b.speed.max() / a.speed.max() - 1) < 1e-3
        assert abs(t95(b) / t95(a) - 1) < 1e-3
        # And much tighter than required: the published default is converged.
        assert np.max(np.abs(a.speed - b.speed)) < 1e-5


def test_published_uses_the_setups_gravity():
    """Results change with g: the rolling resistance f_w m g sets the published top speed."""
    r = ratio(4, 0.316)
    for g in (9.0, 10.5):
        top = first_zero(lambda v: table1_cv(v * r / RPM) * CV / v - K_DRAG * v ** 2 - 0.02 * 260 * g,
                         0.01, 120)
        run = simulate_published(with_gravity(SETUP, g), 4, duration=5)
        assert run.top_speed == pytest.approx(top, rel=1e-10)
        assert run.rolling_resistance[0] == pytest.approx(0.02 * 260 * g)
        assert run.front_load[-1] + run.rear_load[-1] == pytest.approx(260 * g)


# ---------------------------------------------------------------- corrected

def test_extensions_off_agree_with_published_after_one_second():
    """With every extension off the corrected code is the published model, once both see one machine."""
    same = dataclasses.replace(SETUP, published=dataclasses.replace(
        SETUP.published, mass=MP.mass, cg_height=MP.cg_height, cg_from_rear=MP.cg_from_rear,
        rear_rolling_radius=MP.rear_wheel_radius))
    for gear in (2, 4):
        ref = simulate_published(same, gear)
        run = simulate_corrected(same, AccelerationOptions.all_off(start_gear=gear))
        late = ref.time >= 1.0
        assert np.max(np.abs(run.speed[late] / ref.speed[late] - 1)) < 1e-3
        assert np.max(np.abs(run.front_load[late] - ref.front_load[late])) < 2.0
        assert np.max(np.abs(run.engine_force[late] - ref.engine_force[late])) < 2.0
        assert run.top_speed == pytest.approx(ref.top_speed, rel=1e-9)


def corrected_accel(gear, *, clutch=True, mu=1.2, g=G):
    """The corrected force law written out (docs/model/rectilinear.md 3) for the default options."""
    m, b, h, p = MP.mass, MP.cg_from_rear, MP.cg_height, 1.414
    r, launch = ratio(gear, MP.rear_wheel_radius), 8000 * RPM
    s_w = m * g * (b + 0.02 * h) / h
    s_t = min(mu * m * g * (p - b - 0.02 * h) / p / (1 - mu * h / p), mu * m * g)

    def accel(v):
        v = np.asarray(v, dtype=float)
        w = v * r
        slip = clutch & (w < launch)
        power = 0.92 * table1_cv(np.where(slip, launch, w) / RPM) * CV
        s = np.where(slip, power / launch * r, power / np.maximum(v, 1e-12))
        return (np.minimum(s, min(s_w, s_t)) - K_DRAG * v ** 2 - 0.02 * m * g) / m
    return accel, 11000 * RPM / r


def test_corrected_launch_against_solve_ivp():
    """The quadrature t(V) against scipy's Radau on the same force law (written out above) at
    rtol 1e-11: a launch from rest in first gear with clutch slip, wheelie limit and traction
    limit, up to the rev limiter."""
    accel, v_cap = corrected_accel(1)
    hit = lambda t, y: y[0] - v_cap * (1 - 1e-9)   # noqa: E731
    hit.terminal = True
    sol = solve_ivp(lambda t, y: [accel(y[0])], (0, 10), [0.0], method="DOP853", rtol=1e-12, atol=1e-12,
                    events=hit, dense_output=True, max_step=0.01)
    t_cap = sol.t_events[0][0]
    run = simulate_corrected(SETUP, AccelerationOptions(shifting=False, time_step=0.001, duration=5))
    before = run.time < t_cap
    assert np.max(np.abs(run.speed[before] - sol.sol(run.time[before])[0])) < 2e-5   # m/s
    t_run = float(run.time[np.argmax(run.speed >= v_cap * (1 - 1e-6))])
    assert t_run == pytest.approx(t_cap, abs=2e-3)
    assert np.all(run.speed[run.time > t_cap + 0.002] == pytest.approx(v_cap, rel=1e-9))


def test_energy_balance_over_a_corrected_run_without_shifts():
    """Kinetic energy gained = work of the thrust - work of drag and rolling resistance, with
    the thrust of the force law written out and the times of the quadrature."""
    accel, _ = corrected_accel(2, clutch=True)
    run = simulate_corrected(SETUP, AccelerationOptions(shifting=False, start_gear=2, time_step=0.001,
                                                        duration=5))
    t, v = run.time, run.speed
    trap = lambda y: float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))   # noqa: E731
    net_work = trap(MP.mass * accel(v) * v)
    assert 0.5 * MP.mass * v[-1] ** 2 == pytest.approx(net_work, rel=1e-5)
    assert run.engine_speed.max() < SETUP.engine.rev_limit     # the balance never touched the limiter


def test_quadrature_converges_with_the_speed_grid(monkeypatch):
    """Doubling the points of every phase's speed grid cuts the change of the figures at least
    twofold (about fourfold, the trapezoidal rule's order, for most), and the default grid is
    within 1e-6 s of one eight times finer."""
    def figures(scale):
        monkeypatch.setattr(acceleration_corrected, "_N_UNIFORM", int(640 * scale))
        monkeypatch.setattr(acceleration_corrected, "_N_TAIL", int(320 * scale))
        run = simulate_corrected(SETUP, AccelerationOptions(duration=15, time_step=0.001))
        m = compute_metrics(run)
        return np.array([m.time_0_100, m.time_0_200, m.time_quarter_mile])
    half, default, double, finest = (figures(s) for s in (0.5, 1.0, 2.0, 8.0))
    assert np.all(np.abs(half - default) > 2.0 * np.abs(default - double))
    assert np.all(np.abs(default - finest) < 1e-6)


def test_corrected_results_change_with_gravity():
    """The wheelie limit m g (b + f h)/h and the rolling resistance scale with the setup's g: the
    wheelie-limited launch accelerates at (S_w - R)/m with that g."""
    assert wheelie_threshold(with_gravity(SETUP, 10.5)) / wheelie_threshold(SETUP) == pytest.approx(10.5 / 9.8)
    t100 = {}
    for g in (9.0, 10.5):
        run = simulate_corrected(with_gravity(SETUP, g), AccelerationOptions(duration=5))
        accel, _ = corrected_accel(1, g=g)
        i = int(np.argmax(run.time >= 1.0))
        assert run.limit[i] == "wheelie"
        assert run.acceleration[i] == pytest.approx(float(accel(run.speed[i])), rel=1e-9)
        t100[g] = compute_metrics(run).time_0_100
    assert t100[10.5] < t100[9.0] - 0.1


def test_corrected_defaults_metrics_and_limits(corr):
    m = compute_metrics(corr)
    assert corr.variant == "corrected"
    assert np.all(np.isfinite(corr.acceleration)) and corr.speed[0] == 0.0
    # Clutch slip: engine held at the launch speed at rest, finite thrust.
    assert corr.engine_speed[0] == pytest.approx(8000 * RPM)
    assert corr.engine_force[0] < 5000
    # Wheelie limit: the front load never goes negative; the launch is wheelie-limited.
    assert corr.front_load.min() > -1e-6
    assert "wheelie" in set(corr.limit[corr.time < 2])
    # Rev limiter and shifts through all six gears.
    assert corr.engine_speed.max() <= SETUP.engine.rev_limit * (1 + 1e-9)
    assert list(np.unique(corr.gear)) == [1, 2, 3, 4, 5, 6]
    assert np.all(np.diff(corr.gear) >= 0)
    # Five shifts of 0.1 s, each a coast: dV/dt = -(1/2 rho C_D A V^2 + f_w m g)/m, by difference.
    shifting = corr.limit == "shifting"
    assert shifting.sum() == pytest.approx(5 * 0.1 / 0.01, abs=5)
    i = np.flatnonzero(shifting[1:-1] & shifting[:-2] & shifting[2:]) + 1
    slope = (corr.speed[i + 1] - corr.speed[i - 1]) / 0.02
    coast = -(K_DRAG * corr.speed[i] ** 2 + 0.02 * MG_C) / MP.mass
    assert slope == pytest.approx(coast, rel=1e-3)
    # Top speed: drag-limited in 6th, and the run's maximum never exceeds it.
    assert m.top_speed_gear == 6 and m.top_speed_limit == "drag_equilibrium"
    assert m.max_speed <= m.top_speed * (1 + 1e-9)
    assert 250 * KMH < m.top_speed < 290 * KMH
    assert 2.0 < m.time_0_100 < 4.0 < m.time_0_200 < 10.0


def test_against_cycle_world_848_test(corr):
    """The consistent machine at its defaults against Cycle World's instrumented test of a Ducati
    848 (1/4 mile 10.63 s at 213.4 km/h, 0-60 mph 3.0 s, about 117 hp at the rear wheel). These
    pin what motodyn computes, which the README quotes; they are not tuned to the test (see
    docs/model/rectilinear.md 4 for why they differ)."""
    run = simulate_corrected(SETUP, AccelerationOptions(time_step=0.001))
    m = compute_metrics(run)
    assert m.time_quarter_mile == pytest.approx(10.323, abs=0.001)          # Cycle World 10.63 s
    assert m.trap_speed_quarter_mile / KMH == pytest.approx(224.4, abs=0.1)  # 213.4 km/h
    t60 = float(np.interp(60 * MPH, run.speed[:5000], run.time[:5000]))
    assert t60 == pytest.approx(2.866, abs=0.001)                            # 3.0 s
    wheel = 0.92 * engine_power(SETUP.engine, np.linspace(0, 11000, 11001) * RPM).max()
    assert wheel / HP == pytest.approx(127.0, abs=0.05)                      # about 117 hp


def test_metrics_consistent_with_series(corr):
    m = compute_metrics(corr)
    t, v = corr.time, corr.speed
    i = np.argmax(v >= 100 * KMH)
    assert t[i - 1] <= m.time_0_100 <= t[i]
    x = np.concatenate([[0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    j = np.argmax(x >= QUARTER_MILE)
    assert t[j - 1] <= m.time_quarter_mile <= t[j]
    assert m.trap_speed_quarter_mile == pytest.approx(v[j], rel=0.01)
    assert m.wheelie_time == pytest.approx(0.01 * np.sum(corr.limit == "wheelie"), abs=0.02)


def test_traction_limit_governs_with_low_grip():
    run = simulate_corrected(SETUP, AccelerationOptions(friction_coefficient=0.5, wheelie_limit=False))
    assert "traction" in set(run.limit)
    assert np.all(run.engine_force <= 0.5 * run.rear_load + 1e-6)
    assert run.front_load.min() > 0


def test_traction_limit_with_wheelie_limit_off_keeps_the_rear_load_at_most_the_weight():
    """Issue 14, 2: with mu = 1.2 and the wheelie limit off the traction limit used N_r > m g, so
    the machine accelerated at 1.014 mu g. Now a <= mu g - R/m, and a lifted front is reported."""
    run = simulate_corrected(SETUP, AccelerationOptions(wheelie_limit=False, duration=5))
    assert np.all(run.rear_load <= MG_C * (1 + 1e-12))
    lifted = run.front_load < 0
    assert lifted.any() and np.all(run.rear_load[lifted] == pytest.approx(MG_C, rel=1e-12))
    assert np.all(run.engine_force <= 1.2 * run.rear_load * (1 + 1e-12))
    assert run.acceleration.max() <= 1.2 * G * (1 + 1e-12)
    assert run.acceleration.max() == pytest.approx(1.2 * G - (K_DRAG * run.speed[run.acceleration.argmax()] ** 2
                                                              + 0.02 * MG_C) / MP.mass, rel=1e-9)


def test_wheelie_reported_when_not_limited():
    run = simulate_corrected(SETUP, AccelerationOptions(wheelie_limit=False, traction_limit=False))
    assert run.front_load.min() < 0
    assert compute_metrics(run).wheelie_time > 0


def test_chosen_shift_rpm():
    run = simulate_corrected(SETUP, AccelerationOptions(shift_speed=9000 * RPM))
    below_top = run.gear < 6
    assert run.engine_speed[below_top].max() / RPM == pytest.approx(9000, abs=20)


def test_rev_limited_top_speed_in_a_single_gear():
    run = simulate_corrected(SETUP, AccelerationOptions(shifting=False, start_gear=2))
    m = compute_metrics(run)
    assert m.top_speed_limit == "rev_limiter"
    # 11000 rpm in second on the 180/55 ZR17 (0.3149 m): 1151.9 rad/s / 26.810 rad/m = 42.966 m/s.
    assert m.top_speed / KMH == pytest.approx(154.68, abs=0.01)
    late = run.time > 10
    assert np.all(run.speed[late] == pytest.approx(m.top_speed, rel=1e-12))
    assert run.engine_speed.max() / RPM == pytest.approx(11000, rel=1e-9)


def test_longer_shift_time_is_slower():
    fast = compute_metrics(simulate_corrected(SETUP, AccelerationOptions(shift_time=0.05)))
    slow = compute_metrics(simulate_corrected(SETUP, AccelerationOptions(shift_time=0.4)))
    assert slow.time_0_200 > fast.time_0_200 + 3 * 0.3


def test_driveline_losses_cost_time():
    lossless = compute_metrics(simulate_corrected(SETUP, AccelerationOptions(driveline_losses=False)))
    lossy = compute_metrics(simulate_corrected(SETUP))
    assert lossy.time_0_200 > lossless.time_0_200
    assert lossy.top_speed < lossless.top_speed


def test_batch_equals_single_runs():
    fronts, rears = np.array([14, 15, 16]), np.array([38, 41])
    b = simulate_corrected_batch(SETUP, fronts[:, None], rears[None, :])
    for i, f in enumerate(fronts):
        for j, r in enumerate(rears):
            s = dataclasses.replace(SETUP, transmission=dataclasses.replace(
                SETUP.transmission, front_sprocket=int(f), rear_sprocket=int(r)))
            m = compute_metrics(simulate_corrected(s))
            assert b["time_0_200"][i, j] == pytest.approx(m.time_0_200, abs=1e-9)
            assert b["top_speed"][i, j] == pytest.approx(m.top_speed, rel=1e-12)


@pytest.mark.parametrize("make, words", [
    (lambda: AccelerationOptions(shift_speed=12000 * RPM), "above the rev limit"),
    (lambda: AccelerationOptions(launch_speed=11000 * RPM), "not below the rev limit"),
    (lambda: AccelerationOptions(start_gear=7), "gear = 7 does not exist"),
    (lambda: AccelerationOptions(start_gear=0), "gear = 0 does not exist"),
])
def test_invalid_options_raise(make, words):
    with pytest.raises(ValidationError, match=words):
        simulate_corrected(SETUP, make())


@pytest.mark.parametrize("kwargs, words", [
    (dict(shift_time=-1), "shift_time"), (dict(friction_coefficient=0), "friction_coefficient"),
    (dict(duration=math.nan), "duration"), (dict(shifting="yes"), "true or false"),
])
def test_option_values_checked(kwargs, words):
    with pytest.raises(ValidationError, match=words):
        AccelerationOptions(**kwargs)


def test_published_rejects_missing_gear_and_unknown_variant():
    with pytest.raises(ValidationError, match="gear = 0"):
        simulate_published(SETUP, 0)
    with pytest.raises(ValidationError, match="variant = 'exact'"):
        simulate(SETUP, "exact")


def test_simulate_takes_gear_and_options_consistently():
    """Issue 14, 5: simulate() ignored ``gear`` when ``options`` were given."""
    assert simulate(SETUP, "published", gear=3).gear[0] == 3
    assert simulate(SETUP, "corrected", gear=3).options.start_gear == 3
    opts = AccelerationOptions(start_gear=2, shifting=False)
    assert simulate(SETUP, "corrected", gear=2, options=opts).gear[-1] == 2
    assert simulate(SETUP, "corrected", options=opts).gear[-1] == 2
    with pytest.raises(ValidationError, match="gear = 3 contradicts options.start_gear = 2"):
        simulate(SETUP, "corrected", gear=3, options=opts)


@settings(max_examples=25, deadline=None)
@given(front=hst.integers(12, 18), rear=hst.integers(34, 50), mass=hst.floats(150, 400),
       mu=hst.floats(0.3, 1.6), shift=hst.booleans(), wheelie=hst.booleans(), clutch=hst.booleans())
def test_runs_over_slider_ranges_are_physical(front, rear, mass, mu, shift, wheelie, clutch):
    """N_r <= m g at every instant; N_f >= 0 unless a wheelie is reported (wheelie limit off),
    and then N_r = m g; thrust <= mu N_r; the moment balance about the centre of gravity holds
    while both wheels are down. Replaces 'the loads sum to m g', which held by construction."""
    s = dataclasses.replace(SETUP, chassis=dataclasses.replace(SETUP.chassis, rear_mass=mass),
                            transmission=dataclasses.replace(SETUP.transmission, front_sprocket=front,
                                                             rear_sprocket=rear))
    run = simulate_corrected(s, AccelerationOptions(friction_coefficient=mu, shifting=shift,
                                                    wheelie_limit=wheelie, clutch_launch=clutch))
    for name in ("speed", "acceleration", "engine_force", "front_load", "engine_speed"):
        assert np.all(np.isfinite(getattr(run, name))), name
    mp = mass_properties(s)
    mg = mp.mass * G
    assert np.all(run.rear_load <= mg * (1 + 1e-12))
    assert np.all(run.engine_force <= mu * run.rear_load * (1 + 1e-12) + 1e-9)
    down = run.front_load >= 0
    if wheelie:
        assert run.front_load.min() > -1e-6 * mg
    else:
        assert np.all(run.rear_load[~down] == pytest.approx(mg, rel=1e-12))
    b, h = mp.cg_from_rear, mp.cg_height
    moment = run.engine_force * h - 0.02 * mg * h - run.rear_load * b + run.front_load * (1.414 - b)
    assert np.max(np.abs(moment[down]), initial=0) < 1e-9 * mg
    assert run.speed.min() >= 0
