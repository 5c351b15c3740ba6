"""Lap time: a quasi-steady lap of a real circuit (issue 13), setup B overlaid."""

import math
from pathlib import Path

import streamlit as st

from motodyn_core import ValidationError, tracks
from motodyn_core.laptime import LapOptions
from motodyn_core.tables import lap_columns
from motodyn_core.units import KMH
from motodyn_ui import cached_lap, figures_lap, page, plot, state

page.header("Lap time", "A quasi-steady lap on a fixed line: at every point of the circuit the machine turns, "
                        "drives or brakes as hard as its tyres, engine and geometry allow (docs/model/laptime.md). "
                        "No transient roll, no suspension, the rider in the machine's plane.")
which = state.edit_target()
k, v = state.kept, state.value
CUSTOM = "custom"
CIRCUITS = {info.id: info.name for info in tracks.list_tracks()} | {CUSTOM: "Your own track (CSV upload)"}
LINES = {"race": "race line", "centre": "centre line"}
VIEWS = {"speed": "map: speed", "limit": "map: what limits the speed", "gg": "g-g diagram"}
MAP_TITLES = {"speed": "Speed of setup A", "limit": "What limits setup A"}


def load_upload() -> None:
    up = st.session_state.get("lap_upload")
    if up is None:
        return
    data, name = up.getvalue(), Path(up.name).stem
    try:
        cached_lap.uploaded_track(data, name)
    except ValidationError as exc:
        state.flash(f"{up.name} was not loaded: {exc}")
        return
    st.session_state["_lap_custom"] = (name, data)


# The circuit and the upload rerun the page (they change the controls beside them); every other control
# reruns only the lap's fragment (state.rerun_only): the sidebar, the controls and the header stay as they are.
LAP = "laptime_lap"


def run_laps(circuit, line, custom, mu, lean):
    if circuit == CUSTOM:
        track = cached_lap.uploaded_track(custom[1], custom[0])
    else:
        track = tracks.load_track(circuit, line)
    options = LapOptions(friction_coefficient=mu, lean_limit=math.radians(lean))
    setups = page.setups_in_view()
    return track, options, setups, {lab: cached_lap.lap_of(s, track, options) for lab, s in setups.items()}


@st.fragment(key=LAP)
def lap():
    """The lap of A (and B): the times, speed along the lap, a map or g-g view, the summary table, CSVs."""
    circuit, line = v("lap_track", "sepang"), v("lap_line", "race")
    view, mu, lean = v("lap_view", "speed"), v("lap_mu", 1.2), v("lap_lean", 56.0)
    custom = st.session_state.get("_lap_custom")
    if circuit == CUSTOM and not custom:
        st.info("Upload a track as CSV to run a lap on it.")
        return
    computed = page.compute_or_last(f"lap_{circuit}", lambda: run_laps(circuit, line, custom, mu, lean),
                                    "Cannot run this lap")
    if not computed:
        return
    track, options, setups, laps = computed
    # Chart first (see motodyn_ui.page), the lap times drawn above it afterwards.
    notes, speed_row = st.container(), st.container()
    left, right = st.columns(2)
    names, what = [s.name for s in setups.values()], page.slug(f"{track.name}-{track.line}")   # a user's file name
    page.chart(plot.named(figures_lap.speed_figure(laps), f"lap-speed-{what}", names, "corrected"), key="lap_speed",
               where=speed_row)
    # One view at a time beside the table: each chart drawn costs the browser a redraw on every slider move.
    with left:
        above = st.container()
        if view == "gg":
            envelopes = {lab: cached_lap.envelope(s, tuple(x * KMH for x in (80.0, 160.0, 240.0)), options)
                         for lab, s in setups.items()}
            page.chart(plot.named(figures_lap.gg_figure(laps, envelopes, setups["A"].vehicle.gravity),
                                  f"lap-gg-{what}", names, "corrected"), key="lap_gg")
        else:
            page.chart(plot.named(figures_lap.track_map_figure(track, laps["A"], view, MAP_TITLES[view]),
                                  f"lap-map-{view}-{what}", names[:1], "corrected"), key="lap_map")
        above.radio("View", list(VIEWS), format_func=VIEWS.get, horizontal=True, key="lap_view",
                    label_visibility="collapsed")
    with notes:
        times = [f"**{lab}** {figures_lap.lap_time_text(r.lap_time)}" for lab, r in laps.items()]
        if len(laps) == 2:
            gain = laps["B"].lap_time - laps["A"].lap_time
            times.append(f"B {'loses' if gain > 0 else 'gains'} **{abs(gain):.3f} s**")
        if circuit == CUSTOM:
            where = (f"Your track {track.name}: {track.length:.0f} m, {track.direction}, {track.corner_count} "
                     f"corners found, stations every {track.step:.3f} m.")
        else:
            info = tracks.TRACKS[circuit]
            where = (f"{info.name}, {info.layout}: {track.length:.0f} m on the {LINES[line]}, {track.direction}, "
                     f"{track.corner_count} corners found ({info.published_corners} numbered turns); three sectors "
                     "of equal length (the source has no timing lines).")
        st.markdown("Lap time: " + ", ".join(times))
        st.caption(where)
        for lab, res in laps.items():
            if not res.converged:
                st.warning(f"Setup {lab}: the lap did not close within {res.iterations} passes; its time is "
                           "approximate.")
    with right:
        # st.table: the browser re-renders a small HTML table faster than a data grid (measured).
        st.table(page.compare_table({lab: figures_lap.summary_record(r) | figures_lap.sector_record(r)
                                     for lab, r in laps.items()}, figures_lap.SUMMARY_LABELS))
        for lab, res in laps.items():
            page.csv_download(f"Download lap {lab} (CSV)", lambda res=res: lap_columns(res),
                              what="lap", variant=what, setup_name=setups[lab].name,
                              key=f"lap_csv_{lab}")
    if circuit != CUSTOM:
        st.caption(tracks.CREDIT)


circuit = v("lap_track", "sepang")
c1, c2 = st.columns(2)
c1.selectbox("Circuit", list(CIRCUITS), format_func=CIRCUITS.get, key=k("lap_track", "sepang"))
c2.radio("Line", list(LINES), format_func=LINES.get, horizontal=True, key=k("lap_line", "race"),
         disabled=circuit == CUSTOM, help="TUMFTM's race line (a minimum-curvature line for a car) or the "
                                          "centre of the track", **state.reruns(LAP))
if circuit == CUSTOM:
    st.file_uploader("Track CSV: columns x_m, y_m in metres, in the direction of travel, closed "
                     "(optional w_tr_right_m, w_tr_left_m)", type=["csv", "txt"], key="lap_upload",
                     on_change=load_upload)
s1, s2, s3, s4 = st.columns(4)
with s1:
    state.bound(st.slider, f"Front sprocket ({which})", "transmission.front_sprocket", key="lap_front",
                reruns=(LAP,), to_ui=int, to_si=int, min_value=12, max_value=18)
    state.bound(st.slider, f"Rear sprocket ({which})", "transmission.rear_sprocket", key="lap_rear",
                reruns=(LAP,), to_ui=int, to_si=int, min_value=34, max_value=50)
with s2:
    state.bound(st.slider, f"Rear frame with rider, kg ({which})", "chassis.rear_mass", key="lap_mass",
                reruns=(LAP,), min_value=150.0, max_value=400.0, step=1.0)
    state.bound(st.slider, f"Drag area C_D*A, m² ({which})", "vehicle.drag_area", key="lap_cda",
                reruns=(LAP,), min_value=0.15, max_value=0.8, step=0.01)
with s3:
    state.bound(st.slider, f"Rear frame CG height, m ({which})", "chassis.rear_cg_height", key="lap_cgh",
                reruns=(LAP,), min_value=0.4, max_value=0.9, step=0.005, format="%.3f")
    st.slider("Friction coefficient μ (both setups)", 0.6, 1.6, step=0.05, key=k("lap_mu", 1.2), **state.reruns(LAP))
with s4:
    st.slider("Lean limit, deg (both setups)", 40.0, 65.0, step=1.0, key=k("lap_lean", 56.0),
              help="Largest roll of the motorcycle (ground clearance, the tyre's edge)", **state.reruns(LAP))
lap()
