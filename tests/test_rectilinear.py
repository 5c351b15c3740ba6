"""Rectilinear motion (thesis 1.2-1.8; MODEL.md 2-3; issue 3)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import RPM, ValidationError, ducati_848, mass_properties
from motodyn_core.rectilinear import (LIMITS, AccelerationOptions, compute_metrics, engine_power,
                                      simulate, simulate_corrected, simulate_corrected_batch,
                                      simulate_published, traction_threshold, wheelie_threshold)

SETUP = ducati_848()
MG = 260 * 9.8                 # Table 5's machine: the published variant
MP = mass_properties(SETUP)    # the consistent machine: the corrected variant
MG_C = MP.mass * 9.8


@pytest.fixture(scope="module")
def pub():
    return {g: simulate_published(SETUP, g) for g in (2, 4)}


@pytest.fixture(scope="module")
def corr():
    return simulate_corrected(SETUP)


def t95(run):
    return float(run.time[np.argmax(run.speed >= 0.95 * run.speed.max())])


def test_table_1_power_curve_in_cv():
    rpm = np.array([0, 2500, 5000, 7500, 10000, 10500, 11000, 14300])
    cv = engine_power(SETUP.engine, rpm * RPM) / 735.5
    expected = [10, 30, 50, 95, 140, 130, 120, 340 - 0.02 * 14300]   # last: the piece continued
    assert cv == pytest.approx(expected)


def test_road_speed_at_10000_rpm_by_hand(pub):
    # V = 10000 rpm * 2 pi / 60 * r / (gear * 1.84 * 39/15), r = 0.316 m (Table 2 and 5).
    w = 10000 * 2 * math.pi / 60
    for gear, (a, b) in enumerate([(37, 15), (30, 17), (28, 20), (26, 22), (24, 23), (23, 24)], 1):
        expect = w * 0.316 / (a / b * 1.84 * 39 / 15)
        assert SETUP.transmission.overall_ratio(gear) == pytest.approx(a / b * 1.84 * 2.6)
        assert w * 0.316 / SETUP.transmission.overall_ratio(gear) == pytest.approx(expect)
    assert expect * 3.6 == pytest.approx(259.84, abs=0.01)


def test_wheelie_threshold_table_4():
    # S > m g (b + 0.01 h) / h with Table 5's numbers.
    pub = wheelie_threshold(SETUP, consistent_loads=False, variant="published")
    assert pub == pytest.approx(MG * (0.48 + 0.00461) / 0.461)
    assert pub == pytest.approx(2678.5, abs=0.1)
    # The consistent machine: 248.2 kg, centre 0.598 m high, 0.583 m ahead (docs/MODEL.md 7.1).
    assert wheelie_threshold(SETUP) == pytest.approx(248.2 * 9.8 * (0.58347 + 0.02 * 0.59818) / 0.59818,
                                                     rel=1e-4)


def test_traction_threshold_by_hand():
    # S = mu N_r, N_r = m g (p - b - f h)/p + S h/p with Table 5's numbers and f = 0.02.
    n_r0 = MG * (1.414 - 0.480 - 0.02 * 0.461) / 1.414
    pub = traction_threshold(SETUP, 1.2, variant="published")
    assert pub == pytest.approx(1.2 * n_r0 / (1 - 1.2 * 0.461 / 1.414))
    assert pub == pytest.approx(3284.9, abs=0.1)
    assert traction_threshold(SETUP, 1.414 / 0.461, variant="published") == math.inf
    assert traction_threshold(SETUP, 1.414 / MP.cg_height) == math.inf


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


def test_engine_force_exceeds_drag_by_rolling_resistance_at_equilibrium(pub):
    run = pub[2]
    gap = run.engine_force[-1] - run.drag[-1]
    assert gap == pytest.approx(0.02 * MG, abs=1.0)
    assert run.engine_force[-1] != pytest.approx(run.drag[-1], abs=20)


def test_loads_sum_to_weight_at_every_instant(pub, corr):
    for run in pub.values():
        assert np.allclose(run.front_load + run.rear_load, MG, rtol=0, atol=1e-6)
    assert np.allclose(corr.front_load + corr.rear_load, MG_C, rtol=0, atol=1e-6)


def test_motion_equation_holds(pub):
    run = pub[4]
    m_a = 260 * run.acceleration
    assert np.allclose(m_a, run.engine_force - run.drag - 0.02 * MG, atol=1e-6)


def test_within_graphic_m_axes_after_the_first_instants(pub):
    axes = {"speed": (0, 300 / 3.6), "acceleration": (0, 15), "drag": (0, 1000),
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
    # Rev limiter and shifts through all six gears, each with zero thrust while shifting.
    assert corr.engine_speed.max() <= SETUP.engine.rev_limit * (1 + 1e-9)
    assert list(np.unique(corr.gear)) == [1, 2, 3, 4, 5, 6]
    assert np.all(np.diff(corr.gear) >= 0)
    shifting = corr.limit == "shifting"
    assert np.all(corr.engine_force[shifting] == 0)
    assert shifting.sum() == pytest.approx(5 * 0.1 / 0.01, abs=5)
    assert set(corr.limit) <= set(LIMITS)
    # Top speed: drag-limited in 6th, and the run's maximum never exceeds it.
    assert m.top_speed_gear == 6 and m.top_speed_limit == "drag_equilibrium"
    assert m.max_speed <= m.top_speed * (1 + 1e-9)
    assert 250 / 3.6 < m.top_speed < 290 / 3.6
    assert 2.0 < m.time_0_100 < 4.0 < m.time_0_200 < 10.0


def test_metrics_consistent_with_series(corr):
    m = compute_metrics(corr)
    t, v = corr.time, corr.speed
    i = np.argmax(v >= 100 / 3.6)
    assert t[i - 1] <= m.time_0_100 <= t[i]
    x = np.concatenate([[0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    j = np.argmax(x >= 402.336)
    assert t[j - 1] <= m.time_quarter_mile <= t[j]
    assert m.trap_speed_quarter_mile == pytest.approx(v[j], rel=0.01)
    assert m.wheelie_time == pytest.approx(0.01 * np.sum(corr.limit == "wheelie"), abs=0.02)


def test_traction_limit_governs_with_low_grip():
    run = simulate_corrected(SETUP, AccelerationOptions(friction_coefficient=0.5, wheelie_limit=False))
    assert "traction" in set(run.limit)
    assert np.all(run.engine_force <= 0.5 * run.rear_load + 1e-6)
    assert run.front_load.min() > 0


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
    assert m.top_speed == pytest.approx(SETUP.engine.rev_limit / (SETUP.transmission.overall_ratio(2)
                                                                  / MP.rear_wheel_radius))
    assert run.limit[-1] == "rev_limiter" and run.acceleration[-1] == 0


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


def test_variant_is_recorded():
    assert simulate(SETUP, "published", gear=3).variant == "published"
    assert simulate(SETUP, "corrected", gear=3).options.start_gear == 3


def test_deterministic():
    a, b = simulate_corrected(SETUP), simulate_corrected(SETUP)
    assert np.array_equal(a.speed, b.speed) and np.array_equal(a.limit, b.limit)


@settings(max_examples=25, deadline=None)
@given(front=hst.integers(12, 18), rear=hst.integers(34, 50), mass=hst.floats(150, 400),
       mu=hst.floats(0.3, 1.6), shift=hst.booleans(), wheelie=hst.booleans(), clutch=hst.booleans())
def test_runs_over_slider_ranges_are_finite_and_physical(front, rear, mass, mu, shift, wheelie, clutch):
    s = dataclasses.replace(SETUP, chassis=dataclasses.replace(SETUP.chassis, rear_mass=mass),
                            transmission=dataclasses.replace(SETUP.transmission, front_sprocket=front,
                                                             rear_sprocket=rear))
    run = simulate_corrected(s, AccelerationOptions(friction_coefficient=mu, shifting=shift,
                                                    wheelie_limit=wheelie, clutch_launch=clutch))
    for name in ("speed", "acceleration", "engine_force", "front_load", "engine_speed"):
        assert np.all(np.isfinite(getattr(run, name))), name
    assert np.allclose(run.front_load + run.rear_load, (mass + 30.7) * 9.8)
    assert np.all(run.engine_force <= mu * run.rear_load + 1e-6)
    if wheelie:
        assert run.front_load.min() > -1e-6
    assert run.speed.min() >= 0
