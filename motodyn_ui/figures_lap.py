"""Figure builders and table records of the Lap time and Braking pages; no streamlit here.

Plotly figure dicts as :mod:`motodyn_ui.figures` (whose helpers these use): display units at
this edge only (km/h, g, seconds as m:ss), long traces decimated, setup A solid and B dashed.
"""

from __future__ import annotations

import copy
import functools
import math

import numpy as np
from plotly.colors import sample_colorscale
from plotly.subplots import make_subplots

from motodyn_core.braking import BrakeRun
from motodyn_core.envelope import GGEnvelope
from motodyn_core.laptime import LIMITS, Lap
from motodyn_core.tracks import Track

from .figures import COLOURS, MS_TO_KMH, _figure, _layout, _line, decimate

#: Colour of each limit in ``Lap.limit``.
LAP_LIMIT_COLOURS = {"power": "#2ca02c", "traction": "#ff7f0e", "wheelie": "#d62728", "rev_limit": "#8c564b",
                     "lean": "#9467bd", "grip": "#17becf", "braking_grip": "#1f77b4", "stoppie": "#e377c2"}
LIMIT_NAMES = {"power": "power", "traction": "traction", "wheelie": "wheelie", "rev_limit": "rev limit",
               "lean": "lean limit", "grip": "cornering grip", "braking_grip": "braking grip",
               "stoppie": "stoppie"}
#: Speed bands of the map coloured by speed.
SPEED_BANDS = 16
#: Largest number of map stations drawn (every k-th station above it).
MAP_POINTS = 1000
#: Points per trace of the traces against distance (a full-width panel).
DISTANCE_POINTS = 400
#: Lap points drawn in the g-g diagram per setup.
GG_POINTS = 600


def lap_time_text(seconds: float) -> str:
    """A lap time as ``m:ss.sss`` ("" if not finite)."""
    if not math.isfinite(seconds):
        return ""
    minutes, rest = divmod(round(seconds, 3), 60.0)
    return f"{int(minutes)}:{rest:06.3f}"


def delta_time(a: Lap, b: Lap) -> tuple[np.ndarray, np.ndarray]:
    """B's time minus A's at each of A's stations and at the finish line, same track.

    B's passing times are interpolated at A's distances (scaled to A's length if the spacing
    differs). Positive: B is behind (loses time). Returns (distance [m], delta [s]), shape (n+1,).
    """
    s = np.append(a.distance, a.length)
    tb = np.interp(s * (b.length / a.length), np.append(b.distance, b.length), np.append(b.time, b.lap_time))
    return s, tb - np.append(a.time, a.lap_time)


def _segments(x, y, mask):
    """x, y of the segments from each point where ``mask`` holds to the next, NaN between runs."""
    run = np.r_[False, mask[:-1], False]          # segment i joins points i and i + 1
    starts = np.flatnonzero(~run[:-1] & run[1:])
    ends = np.flatnonzero(run[:-1] & ~run[1:])    # a run of segments i0..i1-1 draws points i0..i1
    idx = np.concatenate([np.r_[np.arange(a, b + 1), -1] for a, b in zip(starts, ends)]) if starts.size \
        else np.array([], dtype=int)
    gap = idx < 0
    return np.where(gap, np.nan, np.asarray(x)[idx]), np.where(gap, np.nan, np.asarray(y)[idx])


def _map_stations(track: Track, *values):
    """Every k-th station (at most MAP_POINTS), closed with the first; values sampled alike."""
    k = max(1, -(-track.n // MAP_POINTS))
    idx = np.r_[np.arange(0, track.n, k), 0]
    return idx, [np.asarray(v)[idx] for v in values]


def track_map_figure(track: Track, res: Lap | None, colour_by: str = "speed", title: str = "") -> dict:
    """The track's line to scale, coloured by setup A's speed or by the limit that binds.

    Parameters
    ----------
    track : Track
        Stations x, y [m]; the edges are drawn where the track has widths.
    res : Lap or None
        The lap on that track (None: the line alone, grey).
    colour_by : str
        ``"speed"`` (bands of km/h with a colour bar) or ``"limit"`` (one colour per limit of
        :data:`motodyn_core.laptime.LIMITS`, in the legend).
    title : str
    """
    data = []
    edges = track.edges()
    if edges is not None:
        idx, (xl, yl, xr, yr) = _map_stations(track, *edges)
        for ex, ey, side in ((xl, yl, "left"), (xr, yr, "right")):
            data.append(dict(type="scatter", x=ex, y=ey, mode="lines", name=f"{side} edge", showlegend=False,
                             hoverinfo="skip", line=dict(color="#bbbbbb", width=1)))
    idx, (x, y) = _map_stations(track, track.x, track.y)
    start = dict(type="scatter", x=[track.x[0]], y=[track.y[0]], mode="markers", name="start (s = 0)",
                 marker=dict(symbol="square", size=10, color="black"), hovertemplate="start<extra></extra>")
    if res is None:
        data.append(dict(type="scatter", x=x, y=y, mode="lines", name="line", line=dict(color="#555", width=3)))
    elif colour_by == "limit":
        lim = res.limit[idx]
        for name in LIMITS:
            sel = lim == name
            if sel.any():
                sx, sy = _segments(x, y, sel)
                data.append(dict(type="scatter", x=sx, y=sy, mode="lines", name=LIMIT_NAMES[name],
                                 line=dict(color=LAP_LIMIT_COLOURS[name], width=4), hoverinfo="skip"))
    else:
        v = res.speed[idx] * MS_TO_KMH
        # Bands of a whole number of 5 km/h, so that their labels are exact.
        lo = float(np.floor(res.min_speed * MS_TO_KMH / 10) * 10)
        width = 5.0 * max(1, math.ceil((res.top_speed * MS_TO_KMH - lo) / SPEED_BANDS / 5.0))
        bands = max(1, math.ceil((res.top_speed * MS_TO_KMH - lo) / width))
        hi = lo + bands * width
        band = np.minimum(((v - lo) // width).astype(int), bands - 1)
        colours = sample_colorscale("Viridis", list((np.arange(bands) + 0.5) / bands))
        for j in range(bands):
            sel = band == j
            if sel.any():
                sx, sy = _segments(x, y, sel)
                a, b = lo + width * j, lo + width * (j + 1)
                data.append(dict(type="scatter", x=sx, y=sy, mode="lines", name=f"{a:.0f}-{b:.0f} km/h",
                                 showlegend=False, line=dict(color=colours[j], width=4),
                                 hovertemplate=f"{a:.0f}-{b:.0f} km/h<extra></extra>"))
        # The start marker carries the colour bar of the bands.
        start["marker"].update(color=[float(v[0])], colorscale="Viridis", cmin=lo, cmax=hi, showscale=True,
                               line=dict(color="black", width=2),
                               colorbar=dict(title=dict(text="speed (km/h)", side="bottom"), orientation="h",
                                             thickness=10, len=0.9, y=-0.08, yanchor="top", dtick=50, tickangle=0))
    data.append(start)
    # Every kilometre along the line, to find the speed chart's distances on the map.
    km = np.arange(1000.0, track.length, 1000.0)
    data.append(dict(type="scatter", x=np.interp(km, track.s, track.x), y=np.interp(km, track.s, track.y),
                     mode="markers+text", text=[f"{d / 1000:.0f} km" for d in km], textposition="top right",
                     textfont=dict(size=11, color="#444"), name="every km", showlegend=False,
                     marker=dict(symbol="circle-open", size=7, color="#444"), hoverinfo="skip"))
    # The direction of travel: an arrow along the first 3 % of the lap.
    j = min(track.n - 1, max(1, int(0.03 * track.n)))
    pad = 0.04 * max(float(np.ptp(track.x)), float(np.ptp(track.y)))
    lay = _layout(title or "Track map", 460, hovermode="closest", margin=dict(l=60, r=20, t=50, b=80),
                  showlegend=colour_by == "limit" and res is not None,
                  legend=dict(orientation="h", yref="container", y=0, yanchor="bottom"),
                  annotations=[dict(x=float(track.x[j]), y=float(track.y[j]), ax=float(track.x[0]),
                                    ay=float(track.y[0]), xref="x", yref="y", axref="x", ayref="y", text="",
                                    showarrow=True, arrowhead=3, arrowsize=1.5, arrowwidth=1.5)],
                  # Equal scales: Plotly widens whichever range the figure's shape leaves room for.
                  xaxis=dict(range=[float(track.x.min()) - pad, float(track.x.max()) + pad], constrain="range",
                             showgrid=False, zeroline=False, ticksuffix=" m"),
                  yaxis=dict(range=[float(track.y.min()) - pad, float(track.y.max()) + pad], constrain="range",
                             scaleanchor="x", scaleratio=1, showgrid=False, zeroline=False, ticksuffix=" m"))
    if lay["showlegend"]:
        lay["margin"]["b"] = 90
        lay["height"] = 540
    return _figure(data, lay)


def speed_figure(laps: dict[str, Lap]) -> dict:
    """Speed against distance for each setup and, with two, B's time minus A's along the lap.

    Dotted verticals mark the sector boundaries of the first lap. One figure, so that the
    browser draws both panels in one pass.
    """
    data = []
    first = next(iter(laps.values()))
    two = len(laps) == 2
    for k, (label, res) in enumerate(laps.items()):
        x, y = decimate(res.distance, res.speed * MS_TO_KMH, DISTANCE_POINTS)
        data.append(_line(x, y, f"{label}: {res.setup_name} ({lap_time_text(res.lap_time)})",
                          COLOURS.get(label, "#444"), dash=None if k == 0 else "dash", decim=False))
    if two:
        a, b = laps.values()
        s, dt = delta_time(a, b)
        x, y = decimate(s, dt, DISTANCE_POINTS)
        data.append(_line(x, y, "B - A time", "#333", axis=2, decim=False, fill="tozeroy",
                          fillcolor="rgba(120,120,120,0.2)"))
        lay = _layout("Speed and time along the lap", 560,
                      (2, 1, ("speed (km/h)", "B - A time (s): below 0 B gains"), 0.1, 0.12))
        lay["xaxis"].update(matches="x2", showticklabels=False)
        lay["xaxis2"]["title"] = dict(text="distance (m)")
        lay["yaxis2"]["zeroline"] = True
    else:
        lay = _layout("Speed along the lap", 400, xaxis=dict(title=dict(text="distance (m)")),
                      yaxis=dict(title=dict(text="speed (km/h)")))
    lay["yaxis"]["rangemode"] = "tozero"
    lay["shapes"] = [dict(type="line", xref="x", yref="paper", x0=float(s0), x1=float(s0), y0=0, y1=1,
                          line=dict(color="#999", width=1, dash="dot")) for s0 in first.sector_starts[1:]]
    return _figure(data, lay)


def gg_figure(laps: dict[str, Lap], envelopes: dict[str, GGEnvelope], gravity: float = 9.81) -> dict:
    """The g-g diagram: each lap's (lateral, longitudinal) acceleration and the envelope at a few speeds.

    Parameters
    ----------
    laps : dict of Lap
        By setup label; points every few stations (at most GG_POINTS per lap).
    envelopes : dict of GGEnvelope
        By setup label, each at several speeds (shape (m, n)); B's drawn dashed.
    gravity : float
        The unit of both axes. [m/s^2]
    """
    greys = ["#222222", "#666666", "#9a9a9a", "#c4c4c4"]
    data = []
    for k, (label, env) in enumerate(envelopes.items()):
        speeds = np.atleast_1d(env.speed)
        lat, lon = np.atleast_2d(env.lat_accel), np.atleast_2d(env.long_accel)
        for i, v in enumerate(speeds):
            data.append(dict(type="scatter", x=np.r_[lat[i], lat[i, :1]] / gravity,
                             y=np.r_[lon[i], lon[i, :1]] / gravity, mode="lines",
                             name=f"{label}: envelope at {v * MS_TO_KMH:.0f} km/h", legendgroup=f"env{label}",
                             line=dict(color=greys[i % len(greys)], width=1.5, dash=None if k == 0 else "dash"),
                             hoverinfo="skip"))
    for label, res in laps.items():
        step = max(1, -(-res.speed.size // GG_POINTS))
        data.append(dict(type="scatter", x=res.lat_accel[::step] / gravity, y=res.long_accel[::step] / gravity,
                         mode="markers", name=f"{label}: lap points",
                         marker=dict(color=COLOURS.get(label, "#444"), size=4, opacity=0.5),
                         hovertemplate="lateral %{x:.2f} g, longitudinal %{y:.2f} g<extra></extra>"))
    lay = _layout("g-g diagram", 480, hovermode="closest",
                  margin=dict(l=60, r=20, t=60, b=110),
                  xaxis=dict(title=dict(text="lateral (g), left turns > 0"), zeroline=True),
                  yaxis=dict(title=dict(text="longitudinal (g)"), zeroline=True, scaleanchor="x",
                             scaleratio=1))
    return _figure(data, lay)


def summary_record(res: Lap) -> dict:
    """The lap's figures for :func:`motodyn_ui.page.compare_table` (display units)."""
    dist = np.full(res.speed.size, res.step)
    share = {group: float(dist[np.isin(res.limit, names)].sum() / res.length * 100.0)
             for group, names in (("drive", ("power", "traction", "wheelie", "rev_limit")),
                                  ("braking", ("braking_grip", "stoppie")), ("corner", ("lean", "grip")))}
    return {"lap_time": lap_time_text(res.lap_time), "lap_time_s": res.lap_time,
            "average_kmh": res.length / res.lap_time * MS_TO_KMH, "top_kmh": res.top_speed * MS_TO_KMH,
            "min_kmh": res.min_speed * MS_TO_KMH, "max_lean_deg": float(np.degrees(np.abs(res.lean).max())),
            "drive_pct": share["drive"], "braking_pct": share["braking"], "corner_pct": share["corner"]}


SUMMARY_LABELS = {"lap_time": "lap time (m:s)", "lap_time_s": "lap time (s)", "average_kmh": "average speed (km/h)",
                  "top_kmh": "top speed (km/h)", "min_kmh": "slowest (km/h)", "max_lean_deg": "largest lean (deg)",
                  "drive_pct": "full throttle (% of distance)", "braking_pct": "braking (% of distance)",
                  "corner_pct": "at the cornering limit (% of distance)"}


def sector_record(res: Lap) -> dict:
    """Sector times [s] and where each sector starts, for :func:`motodyn_ui.page.compare_table`."""
    return {f"S{i + 1} from {s0:.0f} m (s)": float(t)
            for i, (s0, t) in enumerate(zip(res.sector_starts, res.sector_times))}


def lap_grid_figure(grid: dict, track_label: str) -> dict:
    """Front x rear sprocket heatmap of lap time [s] (the gearing page's grid)."""
    z = np.asarray(grid["lap_time"], dtype=float)
    text = np.where(np.isfinite(z), np.char.mod("%.2f", np.nan_to_num(z)), "")
    best = np.unravel_index(np.nanargmin(z), z.shape)
    data = [dict(type="heatmap", z=z, x=grid["rear"][0], y=grid["front"][:, 0], text=text, texttemplate="%{text}",
                 colorscale="Viridis", reversescale=True, colorbar=dict(title=dict(text="lap time (s)")),
                 hovertemplate="front %{y} / rear %{x}: %{text} s<extra></extra>")]
    lay = _layout(f"Sprocket grid: lap time on {track_label} (best {grid['front'][best]}/{grid['rear'][best]}, "
                  f"{lap_time_text(float(z[best]))})", 420, hovermode="closest",
                  xaxis=dict(title=dict(text="rear sprocket (teeth)")),
                  yaxis=dict(title=dict(text="front sprocket (teeth)")))
    return _figure(data, lay)


# ---------------------------------------------------------------- braking

BRAKE_PANELS = ("speed (km/h)", "deceleration (m/s²)", "tyre loads (N)")


@functools.lru_cache(maxsize=None)
def _braking_layout() -> dict:
    """Two panels side by side over one full-width panel: readable at a phone's width too."""
    return make_subplots(rows=2, cols=2, specs=[[{}, {}], [{"colspan": 2}, None]], subplot_titles=BRAKE_PANELS,
                         horizontal_spacing=0.1, vertical_spacing=0.18).layout.to_plotly_json()


def braking_figure(runs: dict[tuple[str, bool], BrakeRun]) -> dict:
    """Speed against distance, deceleration and both tyre loads against time, for each stop.

    Parameters
    ----------
    runs : dict
        ``{(setup label, front_only): BrakeRun}``. Colour by setup (A blue, B red; the rear
        load lighter), line by brakes (solid: both, dotted: front only).
    """
    light = {"A": "#7fb8e0", "B": "#f19c9c"}
    data = []
    shown = set()
    for (label, front_only), run in runs.items():
        colour = COLOURS.get(label, "#444")
        dash = "dot" if front_only else None
        name = f"{label}: {'front brake only' if front_only else 'both brakes'}"
        kw = dict(dash=dash, group=name)
        data.append(_line(run.distance, run.speed * MS_TO_KMH, name, colour, **kw))
        data.append(_line(run.time, run.deceleration, name, colour, show=False, axis=2, **kw))
        data.append(_line(run.time, run.front_load, f"{label} front load", colour, axis=3, dash=dash,
                          group=f"front{label}", show=(label, "front") not in shown))
        data.append(_line(run.time, run.rear_load, f"{label} rear load", light.get(label, "#999"), axis=3,
                          dash=dash, group=f"rear{label}", show=(label, "rear") not in shown))
        shown |= {(label, "front"), (label, "rear")}
    lay = _layout("Braking in a straight line", 640, hovermode="closest", **copy.deepcopy(_braking_layout()))
    # Units in the panel titles, none on the y axes: a y title beside the right-hand panel would
    # run into the left one at a phone's width.
    for title in lay["annotations"]:
        title["font"] = dict(size=13)
    lay["xaxis"]["title"] = dict(text="distance (m)")
    lay["xaxis2"]["title"] = dict(text="time (s)")
    lay["xaxis3"]["title"] = dict(text="time (s)")
    for ax in ("yaxis", "yaxis2", "yaxis3"):
        lay[ax]["rangemode"] = "tozero"
    return _figure(data, lay)


def braking_record(both: BrakeRun, front: BrakeRun | None) -> dict:
    """Distances, times, first deceleration and limits of a setup's stops, for compare_table."""
    rec = {}
    for run, tag in ((both, "both brakes"), (front, "front only")):
        if run is None:
            continue
        rec.update({f"distance, {tag} (m)": run.total_distance, f"time, {tag} (s)": run.total_time,
                    f"deceleration at the start, {tag} (m/s²)": float(run.deceleration[0]),
                    f"limited by, {tag}": run.limited_by.replace("_", " ")})
    return rec
