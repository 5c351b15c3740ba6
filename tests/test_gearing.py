"""Gearing analysis (issue 3)."""

import numpy as np
import pytest

from motodyn_core import RPM, ValidationError, ducati_848, mass_properties
from motodyn_core.gearing import gearing_table, road_speed, sprocket_change, sprocket_grid, thrust_curves
from motodyn_core.rectilinear import AccelerationOptions, compute_metrics, simulate_corrected

SETUP = ducati_848()
R = 0.3149   # rolling radius of the consistent machine: the 180/55 ZR17 rear tyre (tire.m, Figure 4)


def test_road_speed_per_gear_by_hand():
    v = road_speed(SETUP, np.array([5000, 10000]) * RPM)
    assert v.shape == (6, 2)
    # 6th at 10000 rpm: 1047.2 rad/s * 0.3149 m / (23/24 * 1.84 * 2.6) = 71.93 m/s.
    assert v[5, 1] == pytest.approx(10000 * RPM * R / (23 / 24 * 1.84 * 2.6))
    assert v[5, 1] == pytest.approx(71.927, abs=1e-3)
    assert v[:, 0] == pytest.approx(v[:, 1] / 2)


def test_gearing_table_figures():
    g = gearing_table(SETUP)
    assert list(g.gear) == [1, 2, 3, 4, 5, 6]
    assert g.overall_ratio[0] == pytest.approx(37 / 15 * 1.84 * 39 / 15)
    assert g.speed_at_rev_limit == pytest.approx(g.speed_at_10000_rpm * 1.1)
    # Low gears hit the limiter, the top two are drag-limited.
    assert list(g.rev_limited) == [True, True, True, True, False, False]
    assert np.all(g.top_speed <= g.speed_at_rev_limit * (1 + 1e-12))
    # The rpm after a shift at speed V is V times the next gear's ratio; drops shrink up the box.
    assert g.engine_speed_after_shift[0] == pytest.approx(g.shift_speed[0] * g.overall_ratio[1] / R)
    assert np.all(np.diff(g.engine_speed_drop[:-1]) < 0) and g.engine_speed_drop[-1] == 0
    # 1 -> 2 at the 11000 rpm limit lands at 11000 * ratio2 / ratio1 rpm.
    assert g.engine_speed_after_shift[0] / RPM == pytest.approx(11000 * (30 / 17) / (37 / 15))


def test_published_top_speeds_match_the_simulation():
    g = gearing_table(SETUP, AccelerationOptions.all_off())
    run = simulate_corrected(SETUP, AccelerationOptions.all_off(start_gear=2, duration=120))
    assert g.top_speed[1] == pytest.approx(run.speed[-1], rel=1e-6)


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
