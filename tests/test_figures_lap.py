"""Figure builders and table records of the Lap time and Braking pages, called directly (issue 13)."""

import dataclasses
import math

import numpy as np
import plotly.graph_objects as go
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import ducati_848
from motodyn_core.braking import brake
from motodyn_core.envelope import gg_envelope
from motodyn_core.laptime import LIMITS, lap
from motodyn_core.tracks import load_track
from motodyn_ui import figures_lap
from motodyn_core.tables import brake_columns, lap_columns

S = ducati_848()
S_B = dataclasses.replace(S, transmission=dataclasses.replace(S.transmission, rear_sprocket=44))
RACE = load_track("brands-hatch", "race")
CENTRE = load_track("brands-hatch", "centre")
LAP_A = lap(S, RACE)
LAP_B = lap(S_B, RACE)


def segment_count(fig: go.Figure, names) -> int:
    """Drawn segments (consecutive points without a gap) over the traces named in ``names``."""
    total = 0
    for tr in fig.data:
        if tr.name in names:
            x = np.asarray(tr.x, dtype=float)
            total += int(np.sum(np.isfinite(x[1:]) & np.isfinite(x[:-1])))
    return total


def test_lap_time_text():
    assert figures_lap.lap_time_text(144.6518) == "2:24.652"
    assert figures_lap.lap_time_text(59.9996) == "1:00.000"      # rounds into the next minute
    assert figures_lap.lap_time_text(101.4) == "1:41.400"
    assert figures_lap.lap_time_text(float("nan")) == ""


def test_delta_time_ends_at_the_lap_time_difference_and_passes_through_the_sectors():
    s, dt = figures_lap.delta_time(LAP_A, LAP_B)
    assert s[0] == 0 and s[-1] == pytest.approx(LAP_A.length)
    assert dt[0] == 0
    assert dt[-1] == pytest.approx(LAP_B.lap_time - LAP_A.lap_time, abs=1e-9)
    # At each sector boundary B is behind by the sum of the sector differences so far.
    cum = np.cumsum(LAP_B.sector_times - LAP_A.sector_times)
    at = np.interp(LAP_A.sector_starts[1:], s, dt)
    assert np.allclose(at, cum[:-1], atol=0.01)
    s0, same = figures_lap.delta_time(LAP_A, LAP_A)
    assert np.all(same == 0)


@pytest.mark.parametrize("track", [RACE, CENTRE])
@pytest.mark.parametrize("colour_by", ["speed", "limit"])
def test_track_map_draws_every_segment_once_to_scale(track, colour_by):
    res = lap(S, track)
    fig = go.Figure(figures_lap.track_map_figure(track, res, colour_by, "map"))
    assert fig.layout.yaxis.scaleanchor == "x" and fig.layout.yaxis.scaleratio == 1
    k = max(1, -(-track.n // figures_lap.MAP_POINTS))
    segments = len(np.arange(0, track.n, k))           # closed: the last station joins the first
    if colour_by == "limit":
        names = {figures_lap.LIMIT_NAMES[n] for n in LIMITS}
        drawn = {tr.name for tr in fig.data} & names
        assert drawn == {figures_lap.LIMIT_NAMES[n] for n in set(res.limit[::k])}
    else:
        names = {tr.name for tr in fig.data if tr.name.endswith("km/h")}
        bar = [tr for tr in fig.data if tr.marker.showscale][0].marker
        assert bar.cmin <= res.min_speed * 3.6 and bar.cmax >= res.top_speed * 3.6
        width = {float(n.split()[0].split("-")[1]) - float(n.split()[0].split("-")[0]) for n in names}
        assert len(width) == 1 and next(iter(width)) % 5 == 0      # equal bands of whole 5 km/h
        assert bar.cmin > res.min_speed * 3.6 - 10 and bar.cmax - res.top_speed * 3.6 < next(iter(width))
    assert segment_count(fig, names) == segments
    edges = [tr for tr in fig.data if str(tr.name).endswith("edge")]
    assert len(edges) == (2 if track.width_left is not None else 0)


def test_track_map_speed_bands_hold_their_speeds():
    fig = go.Figure(figures_lap.track_map_figure(RACE, LAP_A, "speed"))
    lookup = {(round(x, 6), round(y, 6)): v for x, y, v in zip(RACE.x, RACE.y, LAP_A.speed * 3.6)}
    for tr in fig.data:
        if not tr.name.endswith("km/h"):
            continue
        lo, hi = (float(p) for p in tr.name.split()[0].split("-"))
        x, y = np.asarray(tr.x, dtype=float), np.asarray(tr.y, dtype=float)
        starts = np.isfinite(x[:-1]) & np.isfinite(x[1:])      # each segment starts at a station of its band
        v = np.array([lookup[(round(a, 6), round(b, 6))] for a, b in zip(x[:-1][starts], y[:-1][starts])])
        assert np.all((v >= lo - 1e-9) & (v <= hi + 1e-9)), tr.name


def test_track_map_without_a_lap():
    fig = go.Figure(figures_lap.track_map_figure(RACE, None))
    assert [tr.name for tr in fig.data] == ["line", "start (s = 0)", "every km"]
    assert list(fig.data[2].text) == ["1 km", "2 km", "3 km"]          # a 3.9 km line


def test_speed_figure_one_and_two_setups():
    one = go.Figure(figures_lap.speed_figure({"A": LAP_A}))
    assert len(one.data) == 1 and "1:41" in one.data[0].name
    y = np.asarray(one.data[0].y)
    assert y.max() == pytest.approx(LAP_A.top_speed * 3.6) and y.min() == pytest.approx(LAP_A.min_speed * 3.6)
    assert len(one.layout.shapes) == 2                     # the two inner sector boundaries
    two = go.Figure(figures_lap.speed_figure({"A": LAP_A, "B": LAP_B}))
    assert [tr.line.dash for tr in two.data[:2]] == [None, "dash"]
    delta = two.data[2]
    assert delta.yaxis == "y2" and delta.y[-1] == pytest.approx(LAP_B.lap_time - LAP_A.lap_time)
    assert two.layout.xaxis.matches == "x2"


def test_gg_figure_points_in_g_and_closed_envelopes():
    speeds = np.array([80.0, 160.0]) / 3.6
    env = gg_envelope(S, speeds, n=121)
    fig = go.Figure(figures_lap.gg_figure({"A": LAP_A, "B": LAP_B}, {"A": env}, 9.81))
    pts = [tr for tr in fig.data if tr.mode == "markers"]
    assert [tr.name for tr in pts] == ["A: lap points", "B: lap points"]
    step = max(1, -(-LAP_A.speed.size // figures_lap.GG_POINTS))
    assert np.allclose(pts[0].x, LAP_A.lat_accel[::step] / 9.81)
    assert np.allclose(pts[0].y, LAP_A.long_accel[::step] / 9.81)
    lines = [tr for tr in fig.data if tr.mode == "lines"]
    assert len(lines) == 2
    for tr in lines:
        assert tr.x[0] == tr.x[-1] and tr.y[0] == tr.y[-1]
    # The widest point of the envelope at 80 km/h is its lateral limit.
    assert max(np.abs(lines[0].x)) == pytest.approx(env.max_lateral[0] / 9.81)
    assert fig.layout.yaxis.scaleanchor == "x"


def test_summary_record_shares_and_speeds():
    rec = figures_lap.summary_record(LAP_A)
    assert rec["drive_pct"] + rec["braking_pct"] + rec["corner_pct"] == pytest.approx(100.0)
    assert rec["average_kmh"] == pytest.approx(LAP_A.length / LAP_A.lap_time * 3.6)
    assert rec["lap_time"] == figures_lap.lap_time_text(LAP_A.lap_time)
    assert rec["max_lean_deg"] <= 56.0 + 1e-9
    sectors = figures_lap.sector_record(LAP_A)
    assert sum(sectors.values()) == pytest.approx(LAP_A.lap_time)
    assert list(sectors)[0].startswith("S1 from 0 m")


@settings(max_examples=15, deadline=None)
@given(hst.floats(30.0, 290.0), hst.booleans())
def test_braking_figure_ends_where_the_stop_ends(kmh, front_only):
    run = brake(S, kmh / 3.6, 0.0, front_only)
    fig = go.Figure(figures_lap.braking_figure({("A", front_only): run}))
    speed, decel, front, rear = fig.data
    assert speed.x[-1] == pytest.approx(run.total_distance) and speed.y[-1] == pytest.approx(0.0, abs=1e-9)
    assert speed.y[0] == pytest.approx(kmh)
    assert (speed.line.dash == "dot") == front_only
    # Loads add up to the weight at every sample (no vertical acceleration).
    assert np.allclose(np.asarray(front.y) + np.asarray(rear.y), S.vehicle.gravity * 248.2, rtol=2e-3)
    assert max(decel.y) == pytest.approx(run.deceleration.max())


def test_braking_record_and_columns():
    both, front = brake(S, 100 / 3.6), brake(S, 100 / 3.6, front_only=True)
    rec = figures_lap.braking_record(both, front)
    assert rec["distance, both brakes (m)"] == pytest.approx(31.44, abs=0.01)     # docs/model/laptime.md 2
    assert rec["distance, front only (m)"] == pytest.approx(36.5, abs=0.05)
    assert rec["limited by, both brakes"] == "grip" and rec["limited by, front only"] == "front grip"
    assert list(brake_columns(both)) == ["time_s", "speed_kmh", "deceleration_ms2", "distance_m", "front_load_N",
                                         "rear_load_N", "limit"]
    assert list(lap_columns(LAP_A))[:8] == ["distance_m", "speed_kmh", "gear", "engine_rpm", "lean_deg",
                                            "long_accel_ms2", "lat_accel_ms2", "limit"]


def test_lap_grid_figure_marks_the_best_pair():
    grid = {"front": np.array([[14, 14], [15, 15]]), "rear": np.array([[40, 42], [40, 42]]),
            "lap_time": np.array([[101.5, 101.2], [101.9, math.nan]])}
    fig = go.Figure(figures_lap.lap_grid_figure(grid, "Brands Hatch"))
    assert "best 14/42" in fig.layout.title.text and "1:41.200" in fig.layout.title.text
    assert list(fig.data[0].text[1]) == ["101.90", ""]
