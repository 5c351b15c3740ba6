"""Figure builders: results in, Plotly figures out; no streamlit here.

Display units at this edge only (km/h, degrees, rpm). Long time series are
decimated by :func:`decimate` (min and max per bucket, so peaks survive),
because the browser's drawing, not the physics, sets the page's latency.

A figure is a Plotly figure dict, ``{"data": [...], "layout": {...}}``: what
``go.Figure(fig)`` takes and the browser's Plotly draws. Wrapping it in
``go.Figure`` on every rerun cost more than the rest of the script before the
chart (validation ten times more, even unvalidated construction a few ms), so
the pages send the dict as it is (:mod:`motodyn_ui.plot`), and the tests build
``go.Figure`` from it, which checks every property against Plotly's schema.
"""

from __future__ import annotations

import copy
import functools
import math

import numpy as np
import plotly.io as pio
from plotly.subplots import make_subplots

from motodyn_core.rectilinear import AccelerationRun
from motodyn_core.tyre import TyreSize

KMH = 3.6
DEG = 180.0 / math.pi
#: Points per trace after decimation: two per bucket, about one bucket per 3 px of a panel.
MAX_POINTS = 200
COLOURS = {"A": "#1f77b4", "B": "#d62728"}
LIMIT_COLOURS = {"power": "#2ca02c", "clutch": "#9467bd", "traction": "#ff7f0e", "wheelie": "#d62728",
                 "rev_limiter": "#8c564b", "shifting": "#7f7f7f", "drag_equilibrium": "#17becf"}
_BASE = dict(margin=dict(l=50, r=20, t=60, b=100),
             legend=dict(orientation="h", yref="container", y=0, yanchor="bottom"), hovermode="x unified")
#: For figures with a trace per gear: a column of legend entries beside the plot, not under it.
_SIDE_LEGEND = dict(orientation="v", x=1.02, y=1, yanchor="top")


def decimate_index(y, max_points: int = MAX_POINTS) -> np.ndarray:
    """Indices that keep the minimum and maximum of y in each of max_points/2 buckets.

    The first and last samples and every bucket's extremes stay, so the plotted
    curve has the same peaks as the full one; a bucket of NaN keeps one NaN, so
    gaps stay gaps. Inputs no longer than ``max_points`` keep every index.
    """
    y = np.asarray(y, dtype=float)
    n = y.size
    if n <= max_points:
        return np.arange(n)
    buckets = max_points // 2
    size = -(-n // buckets)
    grid = np.pad(y, (0, buckets * size - n), constant_values=np.nan).reshape(buckets, size)
    gap = np.isnan(grid)
    base = np.arange(buckets) * size
    i_min = base + np.argmin(np.where(gap, np.inf, grid), axis=1)
    i_max = base + np.argmax(np.where(gap, -np.inf, grid), axis=1)
    empty = gap.all(axis=1)
    i_min[empty] = base[empty]
    i_max[empty] = base[empty]
    idx = np.unique(np.concatenate([[0, n - 1], i_min, i_max]))
    return idx[idx < n]


def decimate(x, y, max_points: int = MAX_POINTS):
    """(x, y) reduced by :func:`decimate_index`."""
    idx = decimate_index(y, max_points)
    return np.asarray(x)[idx], np.asarray(y, dtype=float)[idx]


@functools.lru_cache(maxsize=None)
def _template(name: str) -> dict:
    return pio.templates[name].to_plotly_json()


def _figure(data: list, layout: dict, template: str = "plotly") -> dict:
    """The figure dict, with the parts of a Plotly template that its traces use (go.Figure adds the default)."""
    tpl = _template(template)
    types = {tr.get("type", "scatter") for tr in data}
    layout["template"] = {"layout": tpl["layout"], "data": {k: v for k, v in tpl["data"].items() if k in types}}
    return {"data": data, "layout": layout}


@functools.lru_cache(maxsize=None)
def _grid_layout(rows: int, cols: int, titles: tuple, hspace: float, vspace: float) -> dict:
    """Axis domains and titles of a subplot grid, computed once per shape."""
    return make_subplots(rows=rows, cols=cols, subplot_titles=list(titles), horizontal_spacing=hspace,
                         vertical_spacing=vspace).layout.to_plotly_json()


def _layout(title: str, height: int, grid: tuple | None = None, **extra) -> dict:
    lay = copy.deepcopy(_grid_layout(*grid)) if grid else {}
    lay.update(copy.deepcopy(_BASE))
    lay.update(title=dict(text=title), height=height)
    lay.update(extra)
    # The margins leave room for every tick label; Plotly's default check of each label against
    # the div's edges measured every label on every redraw (a sixth of Figure 20's drawing).
    for ax in [key for key in lay if key.startswith(("xaxis", "yaxis"))] or ["xaxis", "yaxis"]:
        lay.setdefault(ax, {})["ticklabeloverflow"] = "allow"
    return lay


def _axis(i: int) -> str:
    return "" if i == 1 else str(i)


def _line(x, y, name, colour, *, dash=None, group=None, show=True, width=2, axis=1, decim=True, **kw):
    if decim:
        x, y = decimate(x, y)
    return dict(type="scatter", x=np.asarray(x), y=np.asarray(y, dtype=float), name=name, mode="lines",
                legendgroup=group or name, showlegend=show, xaxis=f"x{_axis(axis)}", yaxis=f"y{_axis(axis)}",
                line=dict(color=colour, dash=dash, width=width), **kw)


def _set_axes(lay: dict, n: int, **props) -> None:
    for i in range(1, n + 1):
        for ax in ("xaxis", "yaxis"):
            key = f"{ax}{_axis(i)}"
            lay.setdefault(key, {}).update(props.get(ax, {}))


# ---------------------------------------------------------------- tyre

def tyre_section_figure(tyre: TyreSize, code: str) -> dict:
    """The tyre's cross-section to scale: a torus of radius t = W/2 on the rim (mm)."""
    w, h, t = tyre.width * 1e3, tyre.height * 1e3, tyre.section_radius * 1e3
    yc = h - t   # centre of the section's circle above the rim line y = 0
    half = math.sqrt(t * t - yc * yc)   # the circle meets the rim line at x = +-half
    theta0 = math.atan2(-yc, half)
    theta = np.linspace(theta0, math.pi - theta0, 120)
    xs = t * np.cos(theta)
    ys = yc + t * np.sin(theta)
    data = [dict(type="scatter", x=np.r_[xs, xs[0]], y=np.r_[ys, ys[0]], fill="toself", mode="lines",
                 name="tyre", line=dict(color="#333"), fillcolor="rgba(60,60,60,0.35)")]
    lim = max(w, h * 2) * 0.75 + 40
    lay = _layout(f"Cross-section of {code} (to scale)", 320, showlegend=False, hovermode="closest",
                  margin=dict(l=50, r=20, t=60, b=40),
                  shapes=[dict(type="rect", x0=-half, x1=half, y0=-25, y1=0, fillcolor="#bbb",
                               line=dict(color="#888"))],
                  annotations=[dict(x=0, y=h + 12, text=f"W = {w:.0f} mm", showarrow=False),
                               dict(x=half + 30, y=h / 2, text=f"H = {h:.1f} mm", showarrow=False,
                                    xanchor="left"),
                               dict(x=0, y=yc, text=f"t = {t:.0f} mm", showarrow=False),
                               dict(x=0, y=-12, text="rim", showarrow=False)],
                  xaxis=dict(range=[-lim, lim], title=dict(text="mm")),
                  yaxis=dict(range=[-40, h + 40], title=dict(text="mm"), scaleanchor="x", scaleratio=1))
    return _figure(data, lay)


# ---------------------------------------------------------------- acceleration

#: Attribute, title, scale and axes of each panel of graphic.m (Figure 19).
PANELS = [("speed", "speed (Km/h)", KMH, (0, 300)),
          ("acceleration", "acceleration (m/s2)", 1.0, (0, 15)),
          ("drag", "aerodynamic (N)", 1.0, (0, 1000)),
          ("engine_force", "engine force (N)", 1.0, (0, 3000)),
          ("front_load", "Dynamic load on the front wheel (N)", 1.0, (-300, 700)),
          ("rear_load", "Dynamic load on the rear wheel (N)", 1.0, (1000, 3000))]


def _intervals(t, mask):
    """(start, end) times of the runs where mask is True."""
    if not mask.any():
        return []
    m = np.r_[False, mask, False].astype(int)
    starts = np.flatnonzero(np.diff(m) == 1)
    ends = np.flatnonzero(np.diff(m) == -1) - 1
    return [(t[a], t[b]) for a, b in zip(starts, ends)]


def _limit_traces(run: AccelerationRun, label: str, axis: int) -> list:
    """The acceleration as one trace per governing limit, joined to its neighbours, gaps elsewhere."""
    idx = decimate_index(run.acceleration, 2 * MAX_POINTS)
    t, y, lim = run.time[idx], run.acceleration[idx], run.limit[idx]
    out = []
    for name, colour in LIMIT_COLOURS.items():
        sel = lim == name
        if not sel.any():
            continue
        show = sel | np.r_[sel[1:], False] | np.r_[False, sel[:-1]]
        keep = show | np.r_[show[1:], False]      # one NaN before each segment is enough for a gap
        ys = np.where(show, y, np.nan)[keep]
        out.append(_line(t[keep], ys, f"{label}: {name.replace('_', ' ')}", colour, group=f"limit-{name}",
                         width=2.5, axis=axis, decim=False))
    return out


def acceleration_figure(runs: dict[str, AccelerationRun]) -> dict:
    """Figure 20: the six outputs of rectilinear_motion.mdl, A solid and B dashed.

    The acceleration of the first run is coloured by what limits it, and the
    intervals with its front wheel up (front load <= 0) are shaded on the load panels.
    """
    data, shapes = [], []
    for k, (label, run) in enumerate(runs.items()):
        colour, dash = COLOURS.get(label, "#444"), None if k == 0 else "dash"
        for i, (name, _, scale, _) in enumerate(PANELS, 1):
            if name == "acceleration" and k == 0:
                data.extend(_limit_traces(run, label, i))
                continue
            data.append(_line(run.time, getattr(run, name) * scale, f"{label}: {run.setup_name} ({run.variant})",
                              colour, dash=dash, group=label, show=(i == 1), axis=i))
        if k == 0:
            for t0, t1 in _intervals(run.time, run.front_load <= 1e-6):
                for ax in (5, 6):
                    shapes.append(dict(type="rect", xref=f"x{ax}", yref=f"y{ax} domain", x0=t0,
                                       x1=max(t1, t0 + 0.02), y0=0, y1=1, fillcolor="rgba(214,39,40,0.15)",
                                       line=dict(width=0), layer="below"))
    lay = _layout("Outputs of the rectilinear motion model (Figure 20)", 620,
                  (2, 3, tuple(p[1] for p in PANELS), 0.07, 0.14), shapes=shapes)
    for title in lay["annotations"]:
        title["font"] = dict(size=12)      # the thesis's load titles are wider than a panel at 14 px
    t_end = float(max(run.time[-1] for run in runs.values()))
    for i, (name, _, scale, (lo, hi)) in enumerate(PANELS, 1):
        late = np.concatenate([getattr(r, name)[r.time >= 0.5] * scale for r in runs.values()])
        top = max(hi, float(np.nanmax(late)) * 1.05)
        low = float(np.nanmin(late))
        bottom = min(lo, low * (1.05 if low < 0 else 0.95))
        lay[f"yaxis{_axis(i)}"]["range"] = [bottom, top]
        lay[f"xaxis{_axis(i)}"]["range"] = [0, t_end]
        if i > 3:
            lay[f"xaxis{_axis(i)}"]["title"] = dict(text="time (s)")
        else:
            # Each column shares its time axis: the top row's tick labels repeat the bottom row's
            # (and cost a sixth of the figure's redraw).
            lay[f"xaxis{_axis(i)}"].update(matches=f"x{i + 3}", showticklabels=False)
    return _figure(data, lay)


def two_gears_figure(runs: dict[str, AccelerationRun]) -> dict:
    """Figure 21: speed and acceleration of the same machine in two gears.

    Labels are ``"gear N"`` (colour per gear) or ``"B: gear N"``, drawn dashed for setup B.
    """
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]
    gears = list(dict.fromkeys(label.split(": ")[-1] for label in runs))
    data = []
    for label, run in runs.items():
        col = palette[gears.index(label.split(": ")[-1]) % len(palette)]
        dash = "dash" if label.startswith("B: ") else None
        data.append(_line(run.time, run.speed * KMH, label, col, dash=dash, axis=1))
        data.append(_line(run.time, run.acceleration, label, col, dash=dash, show=False, axis=2))
    lay = _layout("Acceleration in two gears (Figure 21)", 380,
                  (1, 2, ("speed (Km/h)", "acceleration (m/s2)"), 0.1, 0.1))
    lay["yaxis"]["range"] = [0, 300]
    lay["yaxis2"]["range"] = [0, 15]
    _set_axes(lay, 2, xaxis=dict(title=dict(text="time (s)")))
    return _figure(data, lay)


# ---------------------------------------------------------------- gearing

def gearing_figure(tables: dict, curves: dict, rev_limit_rpm: float) -> dict:
    """Road speed per gear against engine speed (left) and thrust per gear against speed (right).

    One figure, so that the browser draws both panels in one pass. Speed is drawn up to the
    rev limit; thrust comes with drag + rolling resistance, the wheelie and traction limits
    and, dotted, the best shift points. Setup B is dashed; a setup's traces share one legend group.
    """
    rpm = np.array([0.0, rev_limit_rpm])
    data, shapes = [], []
    for k, label in enumerate(tables):
        colour, dash = COLOURS.get(label), None if k == 0 else "dash"
        data += [_line(rpm, v10k * rpm / 10000 * KMH, f"{label} gear {g}", colour, dash=dash, group=label,
                       show=False, decim=False)
                 for g, v10k in zip(tables[label].gear, tables[label].speed_at_10000_rpm)]
        c = curves[label]
        v = c.speed * KMH
        for g in range(c.thrust.shape[0]):
            data.append(_line(v, np.where(c.in_range[g], c.thrust[g], np.nan), f"{label} gear {g + 1}", colour,
                              dash=dash, group=label, width=1.8, axis=2, decim=False))
        data.append(_line(v, c.resistance, f"{label} drag + rolling", "black", dash=dash, axis=2, decim=False))
        data.append(_line(v[[0, -1]], [c.wheelie_limit] * 2, f"{label} wheelie limit", "#d62728", dash="dot",
                          axis=2, decim=False))
        if math.isfinite(c.traction_limit):
            data.append(_line(v[[0, -1]], [c.traction_limit] * 2, f"{label} traction limit", "#ff7f0e",
                              dash="dot", axis=2, decim=False))
        shapes += [dict(type="line", xref="x2", yref="y2 domain", x0=vs * KMH, x1=vs * KMH, y0=0, y1=1,
                        line=dict(color="#999", width=1, dash="dot")) for vs in c.shift_speed]
    lay = _layout("Speed and thrust per gear (dotted verticals: best shift points)", 460,
                  (1, 2, ("road speed per gear", "thrust at the rear wheel"), 0.08, 0.1), hovermode="closest",
                  legend=_SIDE_LEGEND, margin=dict(l=50, r=20, t=80, b=50), shapes=shapes)
    lay["xaxis"]["title"] = dict(text="engine speed (rpm)")
    lay["yaxis"]["title"] = dict(text="speed (km/h)")
    lay["xaxis2"]["title"] = dict(text="speed (km/h)")
    lay["yaxis2"].update(title=dict(text="thrust (N)"), range=[0, 4000])
    return _figure(data, lay)


def heatmap_figure(grid: dict, metric: str) -> dict:
    """Front x rear sprocket heatmap of ``"time_0_200"`` [s] or ``"top_speed"`` [km/h]."""
    z = grid[metric] * (KMH if metric == "top_speed" else 1.0)
    fmt = "%.1f" if metric == "top_speed" else "%.2f"
    text = np.where(np.isfinite(z), np.char.mod(fmt, np.nan_to_num(z)), "not reached")
    title = "0-200 km/h time (s)" if metric == "time_0_200" else "top speed (km/h)"
    data = [dict(type="heatmap", z=z, x=grid["rear"][0], y=grid["front"][:, 0], text=text,
                 texttemplate="%{text}", colorscale="Viridis", reversescale=metric == "time_0_200",
                 colorbar=dict(title=dict(text=title)),
                 hovertemplate="front %{y} / rear %{x}: %{text}<extra></extra>")]
    lay = _layout(f"Sprocket grid: {title}", 420, hovermode="closest",
                  xaxis=dict(title=dict(text="rear sprocket (teeth)")),
                  yaxis=dict(title=dict(text="front sprocket (teeth)")))
    return _figure(data, lay)


# ---------------------------------------------------------------- cornering

def _steer_traces(results: dict, attr: str, scale: float, axis: int = 1, suffix: str = "") -> list:
    return [dict(type="scatter", x=np.ravel(res.steer) * DEG, y=np.ravel(getattr(res, attr)) * scale,
                 mode="lines", name=f"{label}{suffix}", legendgroup=label, showlegend=axis == 1,
                 xaxis=f"x{_axis(axis)}", yaxis=f"y{_axis(axis)}", connectgaps=False,
                 line=dict(color=COLOURS.get(label), dash=None if k == 0 else "dash"))
            for k, (label, res) in enumerate(results.items())]


def turn_figure(results: dict) -> dict:
    """Figures 29 and 33: turn radius, speed and handlebar torque against steering angle.

    One figure of three panels, so that the browser draws them in one pass; the torque panel
    adds the corrected model's parts of the torque for the first setup.
    """
    data = (_steer_traces(results, "radius", 1.0, 1) + _steer_traces(results, "speed", KMH, 2)
            + _steer_traces(results, "torque", 1.0, 3, suffix=": torque"))
    first_label, first = next(iter(results.items()))
    if first.variant == "corrected":
        for attr, col in (("torque_tyre", "#2ca02c"), ("torque_gyro", "#9467bd"),
                          ("torque_weight", "#8c564b"), ("torque_centrifugal", "#17becf")):
            data.append(dict(type="scatter", x=np.ravel(first.steer) * DEG, y=np.ravel(getattr(first, attr)),
                             mode="lines", name=f"{first_label}: {attr.split('_')[1]} part", xaxis="x3",
                             yaxis="y3", line=dict(color=col, dash="dot", width=1.5)))
    lay = _layout("Curvature, velocity (Figure 29) and torque in the handlebar (Figure 33)", 420,
                  (1, 3, ("turn radius R_cr (m)", "speed (km/h)", "handlebar torque (N m)"), 0.07, 0.1))
    _set_axes(lay, 3, xaxis=dict(title=dict(text="steering angle (deg)")))
    return _figure(data, lay)


def tyre_forces_figure(results: dict) -> dict:
    """Figure 31: vertical loads and lateral forces of both tyres against steer."""
    names = [("front_load", "Front load N_f (N)"), ("rear_load", "Rear load N_r (N)"),
             ("front_lateral", "Front lateral force F_sf (N)"), ("rear_lateral", "Rear lateral force F_sr (N)")]
    data = [tr for i, (attr, _) in enumerate(names, 1) for tr in _steer_traces(results, attr, 1.0, i)]
    lay = _layout("Forces acting in the tyres (Figure 31)", 560, (2, 2, tuple(n[1] for n in names), 0.1, 0.16))
    for i in (3, 4):
        lay[f"xaxis{i}"]["title"] = dict(text="steering angle (deg)")
    return _figure(data, lay)


def thrust_steer_figure(results: dict) -> dict:
    """Figure 32: the thrust that holds the speed, against steer."""
    lay = _layout("Motorcycle thrust (Figure 32)", 360, xaxis=dict(title=dict(text="steering angle (deg)")),
                  yaxis=dict(title=dict(text="thrust S (N)")))
    return _figure(_steer_traces(results, "thrust", 1.0), lay)


def roll_family_figure(result, attr: str = "torque", label: str = "torque (N m)") -> dict:
    """A family of curves against steer, one per roll angle (rows of a grid result)."""
    rolls = np.asarray(result.roll)[:, 0] * DEG
    steer = np.asarray(result.steer)[0] * DEG
    values = np.asarray(getattr(result, attr))
    data = [dict(type="scatter", x=steer, y=values[i], mode="lines", name=f"roll {r:.0f} deg")
            for i, r in enumerate(rolls)]
    lay = _layout(f"Roll sweep: {label}", 400, hovermode="closest",
                  xaxis=dict(title=dict(text="steering angle (deg)")), yaxis=dict(title=dict(text=label)))
    return _figure(data, lay)


def roll_angle_figure(ideal_deg, curves: dict) -> dict:
    """Figures 26-27: motorcycle roll against ideal roll for several tyres or CG heights."""
    data = [dict(type="scatter", x=ideal_deg, y=ideal_deg, mode="lines", name="thin tyre (ideal)",
                 line=dict(color="black", dash="dot"))]
    data += [dict(type="scatter", x=ideal_deg, y=np.asarray(roll) * DEG, mode="lines", name=name)
             for name, roll in curves.items()]
    lay = _layout("Roll angle with tyre width and centre of gravity (Figures 26-27)", 380, hovermode="closest",
                  xaxis=dict(title=dict(text="ideal roll angle (deg)")),
                  yaxis=dict(title=dict(text="motorcycle roll angle (deg)")))
    return _figure(data, lay)


def riding_style_figure(styles: dict) -> dict:
    """Figure 28: the motorcycle's roll for the same turn in each riding style."""
    names = list(styles)
    vals = [styles[n] * DEG for n in names]
    data = [dict(type="bar", x=names, y=vals, text=[f"{v:.1f} deg" for v in vals], textposition="outside",
                 marker=dict(color=["#1f77b4", "#d62728", "#2ca02c", "#9467bd"][:len(names)]))]
    lay = _layout("Driving style (Figure 28)", 360, hovermode="closest",
                  yaxis=dict(title=dict(text="motorcycle roll angle (deg)"), range=[0, max(vals) * 1.2]))
    return _figure(data, lay)


# ---------------------------------------------------------------- errata

def errata_torque_figure(steer_deg, published, corrected, roll_deg: float) -> dict:
    """Handlebar torque [N m] against steer [deg] at one roll angle, as published (dashed) and corrected."""
    data = [dict(type="scatter", x=np.asarray(steer_deg), y=np.asarray(y, dtype=float), name=name, mode="lines",
                 line=dict(dash=dash))
            for y, name, dash in ((published, "as published", "dash"), (corrected, "corrected", None))]
    lay = _layout(f"Handlebar torque at {roll_deg:.0f} deg of roll", 380, hovermode="closest",
                  xaxis=dict(title=dict(text="steering angle (deg)")), yaxis=dict(title=dict(text="torque (N m)")))
    return _figure(data, lay, template="plotly_white")
