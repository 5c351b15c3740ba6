"""Gearing: speed and thrust per gear, sprocket changes, a front x rear sprocket grid."""

import dataclasses

import numpy as np
import pandas as pd
import streamlit as st

from motodyn_core import tracks
from motodyn_core.gearing import sprocket_change
from motodyn_core.rectilinear import AccelerationOptions
from motodyn_core.setup import RPM
from motodyn_core.tables import gearing_columns
from motodyn_core.units import KMH
from motodyn_ui import cached, cached_lap, figures, figures_lap, page, plot, state

page.header("Gearing", "Speeds, top speed and rpm drop per gear; thrust per gear with resistance, traction and "
                       "wheelie limits (their crossings are the best shift points); what a sprocket change does.")
which = state.edit_target()
k, v = state.kept, state.value
options = AccelerationOptions()
# The controls sit outside the fragments, and each reruns only the fragments that show what it changes
# (state.rerun_only). The grids are scored over their own sprockets, so a sprocket slider leaves them;
# the primary ratio of A changes them too.
GEARS, GRID, LAP = "gearing_per_gear", "gearing_grid", "gearing_grid_lap"
GEAR_LABELS = {"gear_ratio": "gear ratio", "overall_ratio": "overall ratio",
               "speed_kmh_at_10000_rpm": "km/h at 10000 rpm", "speed_kmh_at_rev_limit": "km/h at rev limit",
               "top_speed_kmh": "top speed km/h", "rev_limited": "rev-limited", "shift_speed_kmh": "shift at km/h",
               "rpm_after_shift": "rpm after shift", "rpm_drop": "rpm drop"}


@st.fragment(key=GEARS)
def per_gear():
    """Speed and thrust per gear, the gear tables and setup A's sprocket changes."""
    setups = page.setups_in_view()
    data = {lab: cached.gearing(s, options) for lab, s in setups.items()}
    tables = {lab: t for lab, (t, _) in data.items()}
    curves = {lab: c for lab, (_, c) in data.items()}
    fig = figures.gearing_figure(tables, curves, state.get("A").engine.rev_limit / RPM)
    page.chart(plot.named(fig, "gearing", [s.name for s in setups.values()], "corrected"), key="gear_fig")

    st.subheader("Per gear")
    for lab, t in tables.items():
        cols = gearing_columns(t)
        st.caption(f"Setup {lab}: {setups[lab].name}")
        page.table(cols, fmt="%.2f", hide_index=True, labels=GEAR_LABELS)
        page.csv_download(f"Download gear table {lab} (CSV)", cols, what="gearing", variant="corrected",
                          setup_name=setups[lab].name, key=f"gear_csv_{lab}")

    a = state.get("A").transmission
    st.subheader(f"Sprocket changes from {a.front_sprocket}/{a.rear_sprocket} (setup A)")
    fd, rd = np.arange(-2, 3), np.arange(-4, 5)
    ch = sprocket_change(state.get("A"), fd[:, None], rd[None, :])
    change = pd.DataFrame(ch.ratio_change * 100, index=[f"front {d:+d}" for d in fd],
                          columns=[f"rear {d:+d}" for d in rd])
    page.table(change, fmt="%+.1f %%")
    st.caption("Change of the overall ratio; speed at a given rpm (and rev-limited top speed per gear) changes by "
               "1/(1 + x) - 1.")


def grid_setup():
    """Setup A with the grid's first sprocket pair, and the grid's front and rear teeth (tuples).

    The grid replaces the sprockets, so setup A enters with the grid's first pair: moving a sprocket
    slider then finds the grid already scored. The name scores nothing: a setup renamed "(edited)" by
    a slider finds the same grid.
    """
    (f0, f1), (r0, r1) = v("grid_front", (13, 17)), v("grid_rear", (36, 48))
    base = state.get("A")
    base = dataclasses.replace(base, name="sprocket grid", transmission=dataclasses.replace(
        base.transmission, front_sprocket=f0, rear_sprocket=r0))
    return base, tuple(range(f0, f1 + 1)), tuple(range(r0, r1 + 1))


@st.fragment(key=GRID)
def sprocket_grid():
    """The front x rear sprocket grid of setup A, scored by acceleration."""
    base, fronts, rears = grid_setup()
    metric = v("grid_metric", "time_0_200")
    grid = page.compute_or_last("sprocket_grid", lambda: cached.grid(base, fronts, rears, options),
                                "Cannot score this grid")
    if grid is None:
        return
    page.chart(plot.named(figures.heatmap_figure(grid, metric), f"sprocket-grid-{metric}", [base.name],
                          "corrected"), key="gear_heatmap")
    st.caption("Ringed: the best pair at the precision shown (every pair that ties there). Each pair is scored by a "
               "full corrected run of setup A from rest.")
    flat = {"front_teeth": grid["front"].ravel(), "rear_teeth": grid["rear"].ravel(),
            "time_0_100_s": grid["time_0_100"].ravel(), "time_0_200_s": grid["time_0_200"].ravel(),
            "quarter_mile_s": grid["time_quarter_mile"].ravel(),
            "top_speed_kmh": grid["top_speed"].ravel() / KMH,
            "top_speed_gear": grid["top_speed_gear"].ravel(), "rev_limited": grid["rev_limited"].ravel()}
    page.csv_download("Download sprocket grid (CSV)", flat, what="sprocket-grid", variant="corrected",
                      setup_name=state.get("A").name, key="gear_grid_csv")


@st.fragment(key=LAP)
def sprocket_grid_lap():
    """The same grid scored by lap time (issue 13), on demand: one batched solve of 0.3-3 s, then cached."""
    if not v("grid_lap", False):
        return
    base, fronts, rears = grid_setup()
    track_id, lap_line = v("grid_lap_track", "sepang"), v("grid_lap_line", "race")
    with st.spinner("Scoring the sprocket pairs by lap time..."):
        lap_grid = page.compute_or_last("sprocket_grid_lap", lambda: cached_lap.sprocket_grid_lap_time(
            base, tracks.load_track(track_id, lap_line), fronts, rears), "Cannot score this grid by lap time")
    if lap_grid is not None:
        where = f"{tracks.TRACKS[track_id].name} ({lap_line} line)"
        page.chart(plot.named(figures_lap.lap_grid_figure(lap_grid, where), f"sprocket-grid-lap-{track_id}",
                              [base.name], "corrected"), key="gear_lap_heatmap")
        st.caption(tracks.CREDIT)
        page.csv_download("Download sprocket grid by lap time (CSV)",
                          {"front_teeth": lap_grid["front"].ravel(), "rear_teeth": lap_grid["rear"].ravel(),
                           "lap_time_s": lap_grid["lap_time"].ravel()}, what=f"sprocket-grid-lap-{track_id}",
                          variant="corrected", setup_name=state.get("A").name, key="gear_lap_grid_csv")


plot.edit_b_note(which)
c1, c2, c3 = st.columns(3)
with c1:
    state.bound(st.slider, f"Front sprocket ({which})", "transmission.front_sprocket", key="gear_front",
                reruns=(GEARS,), to_ui=int, to_si=int, **figures.slider_range("transmission.front_sprocket"))
with c2:
    state.bound(st.slider, f"Rear sprocket ({which})", "transmission.rear_sprocket", key="gear_rear",
                reruns=(GEARS,), to_ui=int, to_si=int, **figures.slider_range("transmission.rear_sprocket"))
with c3:
    state.bound(st.slider, f"Primary ratio ({which})", "transmission.primary_ratio", key="gear_primary",
                reruns=(GEARS, GRID, LAP) if which == "A" else (GEARS,),
                **figures.slider_range("transmission.primary_ratio"))
per_gear()

st.subheader("Sprocket grid")
g1, g2, g3 = st.columns(3)
lo, hi, _ = figures.RANGES["transmission.front_sprocket"]
g1.slider("Front sprockets", lo, hi, key=k("grid_front", (13, 17)), **state.reruns(GRID, LAP))
lo, hi, _ = figures.RANGES["transmission.rear_sprocket"]
g2.slider("Rear sprockets", lo, hi, key=k("grid_rear", (36, 48)), **state.reruns(GRID, LAP))
g3.selectbox("Score", list(figures.GRID_METRICS), key=k("grid_metric", "time_0_200"),
             format_func=lambda m: "{} ({}, {} is better)".format(
                 figures.GRID_METRICS[m][0], figures.GRID_METRICS[m][1],
                 "lower" if figures.GRID_METRICS[m][4] else "higher"), **state.reruns(GRID))
sprocket_grid()

t1, t2, t3 = st.columns(3)
# The switch reruns the page: it enables the circuit and line beside it.
lap_on = t1.toggle("Score the grid by lap time", key=k("grid_lap", False))
t2.selectbox("Circuit", [t.id for t in tracks.list_tracks()], format_func=lambda t: tracks.TRACKS[t].name,
             key=k("grid_lap_track", "sepang"), disabled=not lap_on, **state.reruns(LAP))
t3.radio("Line", ["race", "centre"], horizontal=True, key=k("grid_lap_line", "race"), disabled=not lap_on,
         **state.reruns(LAP))
sprocket_grid_lap()
