"""Quasi-steady lap time (issue 13): circles, a straight against the launch model, invariants, circuits."""

import csv
import dataclasses
import io
import json
import math

import numpy as np
import hypothesis.strategies as hst
import pytest
from hypothesis import given, settings
from scipy.optimize import brentq

from motodyn_core import ValidationError, ducati_848
from motodyn_core.cli import main
from motodyn_core.envelope import max_brake, max_drive, max_lateral
from motodyn_core.gearing import gearing_table
from motodyn_core.laptime import LIMITS, LapOptions, lap, lap_times_for_sprockets, solve_path
from motodyn_core.rectilinear import AccelerationOptions, simulate_corrected
from motodyn_core.tracks import Track, list_tracks, load_track

SETUP = ducati_848()


def circle(radius, step=1.0):
    n = int(round(2 * math.pi * radius / step))
    ds = 2 * math.pi * radius / n
    s = np.arange(n) * ds
    th = s / radius
    return Track(name="circle", line="custom", source="test", s=s, x=radius * np.cos(th),
                 y=radius * np.sin(th), heading=th + math.pi / 2, curvature=np.full(n, 1.0 / radius),
                 width_right=None, width_left=None, length=n * ds, step=ds, smoothing=0.0,
                 turning=2 * math.pi)


def steady_speed(radius, opts):
    return brentq(lambda v: v * v / radius - max_lateral(SETUP, v, opts).value, 1.0, 150.0, xtol=1e-12)


@pytest.mark.parametrize("radius, limit", [(40.0, "lean"), (160.0, "grip")])
def test_circle_is_driven_at_the_lateral_envelopes_speed(radius, limit):
    opts = LapOptions()
    res = lap(SETUP, circle(radius), opts)
    v = steady_speed(radius, opts)
    assert res.lap_time == pytest.approx(2 * math.pi * radius / v, rel=1e-3)
    assert np.ptp(res.speed) < 1e-9 * v
    assert set(res.limit) == {limit}
    assert res.lat_accel == pytest.approx(np.full(res.speed.size, v * v / radius), rel=1e-3)


def test_lap_time_scales_as_sqrt_radius_without_drag():
    # Drag off: the lateral limit does not depend on speed, so v = sqrt(a R) and T = 2 pi sqrt(R/a).
    opts = LapOptions(aerodynamic_drag=False)
    t1, t2 = (lap(SETUP, circle(r), opts).lap_time for r in (40.0, 160.0))
    assert t2 / t1 == pytest.approx(2.0, rel=1e-3)
    # With drag the faster circle is slower than the scaling (drag takes rear grip).
    d1, d2 = (lap(SETUP, circle(r)).lap_time for r in (40.0, 160.0))
    assert d2 / d1 > 2.03


def test_a_long_circle_settles_at_the_launch_models_top_speed():
    # R = 3 km needs little lateral grip; top gear cannot reach the rev limit against drag,
    # so the closure iterates down to the drag equilibrium of the gearing table.
    res = lap(SETUP, circle(3000.0, step=2.0))
    assert res.converged and res.iterations > 1
    assert res.speed == pytest.approx(np.full(res.speed.size, gearing_table(SETUP).top_speed[-1]), rel=1e-4)
    assert set(res.limit) == {"power"} and set(res.gear) == {6}


def test_a_straight_reproduces_the_corrected_launch_model():
    # Same machine, limits and shift rule; the launch model's shift time set to 0 (the lap
    # model shifts without losing drive). Speeds against distance agree to 0.2 % (1 m steps,
    # explicit in V^2), the time to 2 km to 0.05 %.
    run = simulate_corrected(SETUP, AccelerationOptions(shift_time=0.0, duration=40.0, time_step=0.005))
    x = np.concatenate([[0.0], np.cumsum(0.5 * (run.speed[1:] + run.speed[:-1]) * np.diff(run.time))])
    res = solve_path(SETUP, np.zeros(2001), 1.0, start_speed=0.0)
    ref = np.interp(res.distance, x, run.speed)
    far = res.distance >= 5.0
    assert res.speed[far] == pytest.approx(ref[far], rel=2e-3)
    assert res.lap_time == pytest.approx(np.interp(2000.0, x, run.time), rel=5e-4)
    assert {"wheelie", "power"} <= set(res.limit)
    gears = res.gear[np.diff(res.gear, append=res.gear[-1]) != 0]
    assert list(gears) == [1, 2, 3, 4, 5]          # shifts up in order


def test_braking_to_a_lower_speed_on_a_straight_matches_the_closed_form():
    opts = LapOptions(aerodynamic_drag=False, rolling_resistance=False, friction_coefficient=1.0)
    res = solve_path(SETUP, np.zeros(601), 0.5, start_speed=60.0, end_speed=20.0, options=opts)
    assert res.speed[-1] == pytest.approx(20.0, rel=1e-9)
    i = np.argmax(res.limit == "braking_grip")
    assert np.all(res.limit[i:-1] == "braking_grip") and np.all(res.limit[:i] != "braking_grip")
    # From the braking point on: mu g exactly, so x = (V^2 - 20^2)/(2 mu g).
    assert res.long_accel[i:-1] == pytest.approx(np.full(res.speed.size - i - 1, -9.8), rel=1e-9)
    assert 300.0 - res.distance[i] == pytest.approx((res.speed[i] ** 2 - 20.0 ** 2) / (2 * 9.8), rel=1e-9)


@pytest.fixture(scope="module")
def sepang():
    return lap(SETUP, load_track("sepang", "centre", 1.0))


def test_invariants_on_a_circuit(sepang):
    res = sepang
    v, ay = res.speed, res.lat_accel
    # Lap time is the integral of ds / V (trapezoid in 1/V against the solver's mean speed).
    assert res.lap_time == pytest.approx(np.sum(res.step * 0.5 * (1 / v + 1 / np.roll(v, -1))), rel=1e-4)
    assert res.sector_times.sum() == pytest.approx(res.lap_time, rel=1e-12)
    assert res.sector_times.size == 3 and np.all(res.sector_times > 20.0)
    # Never above the lateral ceiling ...
    assert np.all(v <= res.speed_ceiling * (1 + 1e-12))
    assert np.all(np.abs(ay) <= max_lateral(SETUP, v).value * (1 + 1e-9))
    # ... and every step inside the envelope: the drive table is tabulated every 0.05 m/s,
    # so a step just past a shift may use the thrust 0.05 m/s below it.
    drive = np.maximum(max_drive(SETUP, v, ay).value, max_drive(SETUP, np.maximum(v - 0.05, 0), ay).value)
    assert np.all(res.long_accel <= drive + 1e-3)
    assert np.all(-res.long_accel <= max_brake(SETUP, v, ay).value + 1e-3)
    assert res.converged
    assert set(res.limit) <= set(LIMITS)
    assert {"power", "wheelie", "braking_grip", "stoppie", "lean"} <= set(res.limit)
    assert np.all(res.engine_speed <= SETUP.engine.rev_limit * (1 + 1e-12))
    assert np.all(np.abs(res.lean) <= LapOptions().lean_limit * (1 + 1e-9))
    assert res.top_speed == v.max() and res.min_speed == v.min()


BRANDS = load_track("brands-hatch", "race", 2.0)


@settings(max_examples=12, deadline=None)
@given(mu=hst.floats(0.3, 2.5), lean=hst.floats(20.0, 70.0), drag=hst.booleans(),
       mass=hst.floats(150.0, 320.0))
def test_invariants_hold_for_any_machine_and_grip(mu, lean, drag, mass):
    ch = dataclasses.replace(SETUP.chassis, rear_mass=mass - SETUP.chassis.front_mass)
    setup = dataclasses.replace(SETUP, chassis=ch)
    opts = LapOptions(friction_coefficient=mu, lean_limit=math.radians(lean), aerodynamic_drag=drag)
    res = lap(setup, BRANDS, opts)
    v, ay = res.speed, res.lat_accel
    assert res.converged and res.track_name == "brands-hatch" and res.line == "race"
    assert res.lap_time == pytest.approx(np.sum(res.step * 0.5 * (1 / v + 1 / np.roll(v, -1))), rel=1e-3)
    assert np.all(np.abs(ay) <= max_lateral(setup, v, opts).value * (1 + 1e-9))
    drive = np.maximum(max_drive(setup, v, ay, opts).value,
                       max_drive(setup, np.maximum(v - 0.05, 0), ay, opts).value)
    assert np.all(res.long_accel <= drive + 1e-3)
    assert np.all(-res.long_accel <= max_brake(setup, v, ay, opts).value + 1e-3)


@pytest.mark.parametrize("name, line", [("sepang", "race"), ("brands-hatch", "centre")])
def test_halving_the_station_spacing_changes_the_lap_time_little(name, line):
    t1 = lap(SETUP, load_track(name, line, 1.0)).lap_time
    t2 = lap(SETUP, load_track(name, line, 0.5)).lap_time
    assert abs(t2 / t1 - 1) < 3e-3


# Published lap times (data README; docs/model/laptime.md), brackets and not targets:
# comparable racing machines at Sepang (World Supersport qualifying 2014, 2:08.331; World
# Superbike free practice 2015, 2:04.823), Brands Hatch GP (British Superstock 600 mid-field,
# about 1:32.5) and Austin (Moto2 pole 2019, 2:10.875: 765 cm^3, about 140 PS). The 848 of the
# thesis is a road machine of 140 CV with its rider (248 kg) on a point-mass model with
# per-tyre friction circles, so the band is wide: never faster than the superbikes or the
# fastest given, at most 30 % slower than the comparable machine. Not fitted: the parameters
# are the thesis's and motodyn's documented defaults.
COMPARABLE = {"sepang": (124.823, 128.331), "brands-hatch": (None, 92.5), "austin": (None, 130.875)}
# MotoGP pole laps of 2019 (Roadracing World and others): no motorcycle is faster; a band up
# to 1.45 times that.
MOTOGP_POLE = {"sepang": 118.303, "brands-hatch": None, "spielberg": 83.027, "silverstone": 118.168,
               "austin": 123.787}


@pytest.mark.parametrize("info", list_tracks(), ids=lambda i: i.id)
@pytest.mark.parametrize("line", ["centre", "race"])
def test_shipped_circuits_give_plausible_lap_times(info, line):
    res = lap(SETUP, load_track(info.id, line, 2.0))
    t = res.lap_time
    if info.id in COMPARABLE:
        fastest, mid = COMPARABLE[info.id]
        if fastest is not None:
            assert t > fastest
        assert mid < t < 1.3 * mid
    pole = MOTOGP_POLE[info.id]
    if pole is not None:
        assert pole < t < 1.45 * pole
    assert 110 / 3.6 < res.length / t < 170 / 3.6          # a mean speed of a sports machine
    assert 200 / 3.6 < res.top_speed < 290 / 3.6


def test_batch_over_sprockets_equals_single_laps():
    track = load_track("brands-hatch", "race", 2.0)
    fronts, rears = np.array([14, 15, 16]), np.array([37, 39, 42])
    grid = lap_times_for_sprockets(SETUP, track, fronts, rears)
    assert grid.shape == (3, 3)
    for i, f in enumerate(fronts):
        for j, r in enumerate(rears):
            tr = dataclasses.replace(SETUP.transmission, front_sprocket=int(f), rear_sprocket=int(r))
            single = lap(SETUP.__class__(**{**SETUP.__dict__, "transmission": tr}), track).lap_time
            assert grid[i, j] == pytest.approx(single, rel=1e-9)
    assert np.ptp(grid) > 0.1       # gearing matters by more than a tenth of a second


@pytest.mark.parametrize("kwargs", [dict(tolerance=0.0), dict(tolerance=0.5), dict(max_iterations=0),
                                    dict(max_iterations=2.5), dict(friction_coefficient=-1.0)])
def test_bad_options(kwargs):
    with pytest.raises(ValidationError) as exc:
        LapOptions(**kwargs)
    assert exc.value.field == next(iter(kwargs))


def test_bad_inputs():
    track = load_track("brands-hatch", "race", 2.0)
    with pytest.raises(ValidationError, match="tracks.Track"):
        lap(SETUP, "brands-hatch")
    with pytest.raises(ValidationError):
        lap(SETUP, track, sectors=0)
    with pytest.raises(ValidationError):
        lap(SETUP, track, options=AccelerationOptions())
    with pytest.raises(ValidationError):
        solve_path(SETUP, [0.0, np.nan, 0.0], 1.0, start_speed=10.0)
    with pytest.raises(ValidationError):
        solve_path(SETUP, np.zeros(10), 0.0, start_speed=10.0)
    with pytest.raises(ValidationError):
        solve_path(SETUP, np.zeros(10), 1.0, start_speed=-1.0)
    with pytest.raises(ValidationError):
        lap_times_for_sprockets(SETUP, track, [7], [39])
    with pytest.raises(ValidationError):
        lap_times_for_sprockets(SETUP, track, [15], [39.5])


def test_cli_csv_and_summary(capsys, tmp_path):
    assert main(["lap", "--track", "brands-hatch", "--line", "race", "--step-m", "2"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert list(rows[0])[:8] == ["distance_m", "speed_kmh", "gear", "engine_rpm", "lean_deg", "long_accel_ms2",
                                 "lat_accel_ms2", "limit"]
    ref = lap(SETUP, load_track("brands-hatch", "race", 2.0))
    assert len(rows) == ref.speed.size
    assert float(rows[10]["speed_kmh"]) == pytest.approx(ref.speed[10] * 3.6, rel=1e-9)
    assert main(["lap", "--track", "Brands Hatch", "--line", "race", "--step-m", "2", "--summary"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["lap_time_s"] == pytest.approx(ref.lap_time, rel=1e-12)
    assert rec["sector_times_s"] == pytest.approx(list(ref.sector_times), rel=1e-12)
    assert rec["track_length_m"] == pytest.approx(ref.length, rel=1e-12)
    assert rec["top_speed_kmh"] == pytest.approx(ref.top_speed * 3.6, rel=1e-12)
    assert rec["min_speed_kmh"] == pytest.approx(ref.min_speed * 3.6, rel=1e-12)
    # A user's file: a 100 m circle as x_m, y_m.
    th = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    f = tmp_path / "ring.csv"
    f.write_text("x_m,y_m\n" + "".join(f"{100 * math.cos(a)},{100 * math.sin(a)}\n" for a in th))
    assert main(["lap", "--track", str(f), "--summary"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["lap_time_s"] == pytest.approx(2 * math.pi * 100 / steady_speed(100.0, LapOptions()), rel=2e-3)


@pytest.mark.parametrize("argv", [["lap"], ["lap", "--track", "nowhere"], ["lap", "--track", "sepang", "--step-m", "0"],
                                  ["lap", "--track", "sepang", "--line", "outer"],
                                  ["lap", "--track", "/no/such/file.csv"],
                                  ["lap", "--track", "sepang", "--lean-limit-deg", "85"]])
def test_cli_bad_input_exits_2_with_one_line(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and err.count("\n") == 1
