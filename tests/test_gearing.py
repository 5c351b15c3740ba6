"""Gearing analysis (issue 3)."""

import numpy as np
import pytest
from scipy.optimize import brentq

from motodyn_core import RPM, ValidationError, ducati_848, mass_properties
from motodyn_core.gearing import gearing_table, road_speed, sprocket_change, sprocket_grid, thrust_curves
from motodyn_core.rectilinear import AccelerationOptions, compute_metrics, simulate_corrected
from motodyn_core.units import KMH

SETUP = ducati_848()
R = 0.3149   # rolling radius of the consistent machine: the 180/55 ZR17 rear tyre (tire.m, Figure 4)


def test_road_speed_per_gear_by_hand():
    v = road_speed(SETUP, np.array([5000, 10000]) * RPM)
    assert v.shape == (6, 2)
    # 6th at 10000 rpm: 1047.2 rad/s * 0.3149 m / (23/24 * 1.84 * 2.6) = 71.93 m/s.
    assert v[5, 1] == pytest.approx(10000 * RPM * R / (23 / 24 * 1.84 * 2.6))
    assert v[5, 1] == pytest.approx(71.927, abs=1e-3)
    assert v[:, 0] == pytest.approx(v[:, 1] / 2)


GEARS = [(37, 15), (30, 17), (28, 20), (26, 22), (24, 23), (23, 24)]   # Figure 12
MP = mass_properties(SETUP)


def table1_w(w):
    """Thesis Table 1 transcribed, at engine speed w [rad/s], the last piece continued. [W]"""
    rpm = np.asarray(w, dtype=float) / RPM
    return 735.5 * np.where(rpm < 5000, 10 + 0.008 * rpm,
                            np.where(rpm < 10000, -40 + 0.018 * rpm, np.maximum(340 - 0.02 * rpm, 0)))


def ratio(gear):
    a, b = GEARS[gear - 1]
    return a / b * 1.84 * 39 / 15 / R


def equilibrium(gear, eta, v_hi):
    """First speed where eta P/V = drag + rolling on the consistent machine, by Brent's method."""
    def a(v):
        return eta * table1_w(v * ratio(gear)) / v - 0.5 * 1.167 * 0.35 * v ** 2 - 0.02 * MP.mass * 9.8
    v = np.linspace(1.0, v_hi, 100_001)
    j = int(np.argmax(a(v) <= 0))
    return brentq(a, v[j - 1], v[j], xtol=1e-12) if j else None


def test_gearing_table_figures():
    g = gearing_table(SETUP)
    assert list(g.gear) == [1, 2, 3, 4, 5, 6]
    assert g.overall_ratio[0] == pytest.approx(37 / 15 * 1.84 * 39 / 15)
    assert g.speed_at_rev_limit == pytest.approx(g.speed_at_10000_rpm * 1.1)
    # Low gears hit the limiter, the top two are drag-limited: each top speed by hand, the
    # rev-limited at 11000 rpm, the others where 0.92 P/V of Table 1 meets drag and rolling.
    assert list(g.rev_limited) == [True, True, True, True, False, False]
    for gear in range(1, 7):
        v_limit = 11000 * RPM / ratio(gear)
        expect = equilibrium(gear, 0.92, v_limit) if gear >= 5 else v_limit
        assert g.top_speed[gear - 1] == pytest.approx(expect, rel=1e-10)
    assert g.top_speed[5] / KMH == pytest.approx(269.43, abs=0.01)


def test_shift_points_are_the_crossings_of_table_1_thrust():
    """Replaces 'rpm after the shift = shift speed x next ratio', which restated the code: each
    upshift is where the next gear's Table 1 thrust reaches this gear's (Brent), or at the rev
    limit when it never does below it; the grid resolves the crossing to 0.18 % of that speed."""
    g = gearing_table(SETUP)
    for k in range(1, 6):
        v_limit = 11000 * RPM / ratio(k)
        gap = lambda v: table1_w(v * ratio(k + 1)) - table1_w(v * ratio(k))   # noqa: E731
        expect = brentq(gap, 0.3 * v_limit, v_limit) if gap(v_limit) > 0 else v_limit
        assert g.shift_speed[k - 1] == pytest.approx(expect, abs=0.0018 * v_limit)
        after = g.engine_speed_after_shift[k - 1]
        assert after == pytest.approx(expect * ratio(k + 1), abs=0.0018 * v_limit * ratio(k + 1))
    assert np.all(np.diff(g.engine_speed_drop[:-1]) < 0) and g.engine_speed_drop[-1] == 0
    # 1 -> 2 at the 11000 rpm limit lands at 11000 * ratio2 / ratio1 rpm.
    assert g.engine_speed_after_shift[0] / RPM == pytest.approx(11000 * (30 / 17) / (37 / 15))


def test_published_top_speeds_match_the_simulation():
    """Replaces a comparison of the root finder with itself: every extension off (no limiter, no
    losses), second gear settles on Table 1's last piece continued, found by Brent's method,
    and a 120 s run approaches it from below."""
    g = gearing_table(SETUP, AccelerationOptions.all_off())
    expect = equilibrium(2, 1.0, 17000 * RPM / ratio(2))
    assert g.top_speed[1] == pytest.approx(expect, rel=1e-10)
    assert g.top_speed[1] * ratio(2) / RPM == pytest.approx(14362.9, abs=0.1)   # above Table 1's 11000 rpm
    run = simulate_corrected(SETUP, AccelerationOptions.all_off(start_gear=2, duration=120))
    assert run.speed.max() <= expect * (1 + 1e-9) and run.speed[-1] == pytest.approx(expect, rel=1e-6)


def test_sprocket_change_percentages():
    c = sprocket_change(SETUP, front_delta=np.array([-1, 0, 1]), rear_delta=np.array([0, 2, 0]))
    assert c.ratio_change == pytest.approx([15 / 14 - 1, 41 / 39 - 1, 15 / 16 - 1])
    assert c.speed_change == pytest.approx([14 / 15 - 1, 39 / 41 - 1, 16 / 15 - 1])
    assert c.ratio_change[0] == pytest.approx(0.0714, abs=1e-4)
    with pytest.raises(ValidationError):
        sprocket_change(SETUP, front_delta=-15)


def test_thrust_curves_and_best_shift_points():
    v = np.linspace(5, 80, 300)
    c = thrust_curves(SETUP, v)
    assert c.thrust.shape == (6, 300)
    # Lower gears pull harder at the same (low) speed.
    assert np.all(np.diff(c.thrust[:, 10]) < 0)
    mp = mass_properties(SETUP)
    assert c.wheelie_limit == pytest.approx(mp.mass * 9.8 * (mp.cg_from_rear + 0.02 * mp.cg_height) / mp.cg_height)
    assert c.wheelie_limit == pytest.approx(2421.2, abs=0.1)
    # At each best shift speed the next gear pulls at least as hard.
    for k, vs in enumerate(c.shift_speed):
        i = np.searchsorted(v, vs)
        if vs < SETUP.engine.rev_limit / (SETUP.transmission.overall_ratio(k + 1) / R) * 0.999:
            assert c.thrust[k + 1, i] >= c.thrust[k, i] * 0.99
    assert c.resistance[0] == pytest.approx(0.5 * 1.167 * 0.35 * 25 + 0.02 * 248.2 * 9.8)
    with pytest.raises(ValidationError):
        thrust_curves(SETUP, [0, 10])


def test_sprocket_grid_scores_every_pair():
    g = sprocket_grid(SETUP, np.arange(13, 18), np.arange(36, 49))
    assert g["time_0_200"].shape == (5, 13)
    assert np.all(np.isfinite(g["time_0_200"]))
    i, j = 2, 3   # 15/39, the stock gearing
    assert (g["front"][i, j], g["rear"][i, j]) == (15, 39)
    stock = compute_metrics(simulate_corrected(SETUP))
    assert g["time_0_200"][i, j] == pytest.approx(stock.time_0_200, abs=1e-9)
    assert g["top_speed"][i, j] == pytest.approx(stock.top_speed)
    with pytest.raises(ValidationError):
        sprocket_grid(SETUP, [5], [40])
