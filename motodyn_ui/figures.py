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
import textwrap

import numpy as np
import plotly.io as pio
from plotly.subplots import make_subplots

from motodyn_core.rectilinear import AccelerationRun
from motodyn_core.tyre import TyreSize
from motodyn_core.units import KMH

#: Multiplier from m/s to km/h, from the core's one units module (``units.KMH`` is one km/h in m/s).
MS_TO_KMH = 1.0 / KMH
DEG = 180.0 / math.pi
#: Points per trace after decimation: two per bucket, about one bucket per 3 px of a panel.
MAX_POINTS = 200
#: Setup A blue, setup B magenta: neither is a limit's colour (wheelie red, shifting grey, ...), and B's
#: lines are dashed as well, so the pair reads without colour.
COLOURS = {"A": "#1f77b4", "B": "#e7298a"}
LIMIT_COLOURS = {"power": "#2ca02c", "clutch": "#9467bd", "traction": "#ff7f0e", "wheelie": "#d62728",
                 "rev_limiter": "#8c564b", "shifting": "#7f7f7f", "drag_equilibrium": "#17becf"}
#: One colour per gear, first gear first (hues apart from A's blue, B's magenta,
#: the wheelie red, the traction orange, the shifting grey and the resistance black).
GEAR_COLOURS = ["#1b9e77", "#6a3d9a", "#003f5c", "#66a61e", "#a6761d", "#17becf", "#bcbd22", "#8c564b"]


def gear_colour(gear: int) -> str:
    """The colour of gear ``gear`` (1-based) on every chart."""
    return GEAR_COLOURS[(int(gear) - 1) % len(GEAR_COLOURS)]
#: Below this chart width [px] a figure with subplots stacks them (see :func:`_stacked`, motodyn_ui.plot).
NARROW = 600
#: Every setup slider's range in display units, one per setup field, on every page that shows it
#: (min, max, step). Inside the setup's own validated range: a slider never offers what it rejects.
RANGES = {"transmission.front_sprocket": (12, 18, 1), "transmission.rear_sprocket": (34, 52, 1),
          "transmission.primary_ratio": (1.5, 2.2, 0.01), "vehicle.drag_area": (0.15, 0.8, 0.01),
          "published.mass": (150.0, 400.0, 1.0), "published.cg_height": (0.3, 0.9, 0.005),
          "published.cg_from_rear": (0.3, 1.0, 0.005), "chassis.rear_mass": (150.0, 400.0, 1.0),
          "chassis.rear_cg_height": (0.3, 0.9, 0.005), "chassis.rear_cg_from_rear": (0.3, 1.0, 0.005),
          "chassis.caster": (18.0, 35.0, 0.5), "chassis.trail": (0.05, 0.15, 0.001)}


def slider_range(path: str) -> dict:
    """``min_value``, ``max_value`` and ``step`` of the slider for setup field ``path`` (see :data:`RANGES`)."""
    lo, hi, step = RANGES[path]
    return dict(min_value=lo, max_value=hi, step=step)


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


def _wrap(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` characters at spaces, Plotly's ``<br>`` kept."""
    return "<br>".join(line for part in text.split("<br>") for line in textwrap.wrap(part, width) or [""])


#: Title lines [characters] and font [px] per chart width: the base, below 900 px, below NARROW.
_TITLE_FITS = [(None, 70, 17), (900, 44, 15), (NARROW, 28, 14)]


def _fit_title(layout: dict) -> None:
    """Break the title into lines that fit the chart at each width (wider titles ran off narrow charts).

    Adds the breaks for narrower charts to the layout variants of ``layout.meta.narrow`` (see
    motodyn_ui.plot); each added line grows the top margin and the height by 22 px.
    """
    text = layout["title"]["text"]
    lines0 = text.count("<br>") + 1
    base_margin, base_height = dict(layout.get("margin") or _BASE["margin"]), layout["height"]
    size0 = layout["title"].get("font", {}).get("size", 17)
    variants = layout.setdefault("meta", {}).setdefault("narrow", [])
    panel_titles = any(v["layout"].get("annotations") for v in variants)      # a grid's subplot titles
    for below, width, size in _TITLE_FITS:
        if below is None:
            patch = layout
        else:
            patch = next((v["layout"] for v in variants if v["below"] == below), None)
            if patch is None:
                patch = {}
                variants.append({"below": below, "layout": patch})
        wrapped = _wrap(text, width)
        extra = 22 * (wrapped.count("<br>") + 1 - lines0)
        margin = dict(patch.get("margin", base_margin))
        margin["t"] += extra
        height = patch.get("height", base_height) + extra
        if below == NARROW and not panel_titles and layout.get("showlegend", True):
            # The legend under the plot wraps to several rows on a phone: room for it, not the plot's.
            margin["b"] += 100
            height += 100
        # Hung from the top of the chart, so its lines grow into the margin made for them (Plotly
        # centres a title in the top margin, where a second line ran into the panels' titles).
        patch.update(margin=margin, height=height,
                     title=dict(layout["title"], text=wrapped, font=dict(size=min(size, size0)), yref="container",
                                y=1, yanchor="top", pad=dict(t=14)))


def _figure(data: list, layout: dict, template: str = "plotly") -> dict:
    """The figure dict, with the parts of a Plotly template that its traces use (go.Figure adds the default)."""
    _fit_title(layout)
    tpl = _template(template)
    types = {tr.get("type", "scatter") for tr in data}
    layout["template"] = {"layout": tpl["layout"], "data": {k: v for k, v in tpl["data"].items() if k in types}}
    return {"data": data, "layout": layout}


@functools.lru_cache(maxsize=None)
def _grid_layout(rows: int, cols: int, titles: tuple, hspace: float, vspace: float) -> dict:
    """Axis domains and titles of a subplot grid, computed once per shape."""
    return make_subplots(rows=rows, cols=cols, subplot_titles=list(titles), horizontal_spacing=hspace,
                         vertical_spacing=vspace).layout.to_plotly_json()


@functools.lru_cache(maxsize=None)
def _regrid(titles: tuple, cols: int, below: int) -> dict:
    """A layout patch that redraws a grid's panels ``cols`` wide, for charts narrower than ``below`` px.

    Plotly lays subplots out in fractions of the chart, so six panels side by side in a narrow
    column are too small to read and their titles overlap; the browser applies the patch that
    fits the chart's width (motodyn_ui.plot). Panels keep their axis numbers (row-major in both).
    """
    n = len(titles)
    rows = -(-n // cols)
    panel, gap, top, bottom = 230, 90, 60, 190
    plot_h = rows * panel + (rows - 1) * gap
    g = _grid_layout(rows, cols, titles, 0.12 if cols > 1 else 0.0, gap / plot_h if rows > 1 else 0.0)
    patch = {key: {"domain": val["domain"], **({"showticklabels": True} if key.startswith("xaxis") else {})}
             for key, val in g.items() if key.startswith(("xaxis", "yaxis")) and int(key[5:] or 1) <= n}
    patch["annotations"] = [dict(a, font=dict(size=12)) for a in g["annotations"]]
    patch.update(height=plot_h + top + bottom, margin=dict(l=50, r=20, t=top, b=bottom))
    return {"below": below, "layout": patch}


def _layout(title: str, height: int, grid: tuple | None = None, **extra) -> dict:
    lay = copy.deepcopy(_grid_layout(*grid)) if grid else {}
    lay.update(copy.deepcopy(_BASE))
    lay.update(title=dict(text=title), height=height)
    if grid and grid[1] > 1:
        variants = [_regrid(grid[2], 1, NARROW)] + ([_regrid(grid[2], 2, 900)] if grid[1] > 2 else [])
        lay["meta"] = {"narrow": copy.deepcopy(variants)}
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
    lay = _layout(f"Cross-section of {code}<br>(to scale)", 340, showlegend=False, hovermode="closest",
                  margin=dict(l=50, r=20, t=80, b=40),
                  shapes=[dict(type="rect", x0=-half, x1=half, y0=-25, y1=0, fillcolor="#bbb",
                               line=dict(color="#888"))],
                  annotations=[dict(x=0, y=h + 12, text=f"W = {w:.0f} mm", showarrow=False),
                               # Inside the section: beside it, the label ran off charts in narrow columns.
                               dict(x=0, y=yc + t * 0.6, text=f"H = {h:.1f} mm", showarrow=False),
                               dict(x=0, y=yc + t * 0.25, text=f"t = {t:.0f} mm", showarrow=False),
                               dict(x=0, y=-12, text="rim", showarrow=False)],
                  xaxis=dict(range=[-lim, lim], title=dict(text="mm")),
                  yaxis=dict(range=[-40, h + 40], title=dict(text="mm"), scaleanchor="x", scaleratio=1))
    return _figure(data, lay)


# ---------------------------------------------------------------- acceleration

#: Attribute, title, scale and axes of each panel of graphic.m (Figure 19).
PANELS = [("speed", "speed (km/h)", MS_TO_KMH, (0, 300)),
          ("acceleration", "acceleration (m/s²)", 1.0, (0, 15)),
          ("drag", "aerodynamic drag (N)", 1.0, (0, 1000)),
          ("engine_force", "engine force (N)", 1.0, (0, 3000)),
          ("front_load", "front wheel load (N)", 1.0, (-300, 700)),
          ("rear_load", "rear wheel load (N)", 1.0, (1000, 3000))]
#: The published model's first instants (F = P/V at V -> 0) are left out of its axis ranges [s].
PUBLISHED_START = 0.5


def _intervals(t, mask):
    """(start, end) times of the runs where mask is True."""
    if not mask.any():
        return []
    m = np.r_[False, mask, False].astype(int)
    starts = np.flatnonzero(np.diff(m) == 1)
    ends = np.flatnonzero(np.diff(m) == -1) - 1
    return [(t[a], t[b]) for a, b in zip(starts, ends)]


def run_name(label: str, run: AccelerationRun) -> str:
    """Legend name of a run: its setup and which model ran it."""
    model = "as published" if run.variant == "published" else "corrected model"
    return f"{label}: {run.setup_name}, {model}"


def _limit_traces(run: AccelerationRun, label: str, axis: int, dash=None) -> list:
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
        out.append(_line(t[keep], ys, f"{label}: {name.replace('_', ' ')}", colour, dash=dash,
                         group=f"limit-{name}" if dash is None else f"{label}-limit-{name}",
                         width=2.5, axis=axis, decim=False))
    return out


def axis_range(values: list, default: tuple) -> list:
    """A y range holding every value (5 % headroom) and at least ``default``."""
    v = np.concatenate([np.ravel(x) for x in values])
    v = v[np.isfinite(v)]
    if not v.size:
        return list(default)
    lo, hi = float(v.min()), float(v.max())
    pad = 0.05 * max(hi - lo, 1e-9)
    return [min(default[0], lo - pad), max(default[1], hi + pad)]


def acceleration_figure(runs: dict[str, AccelerationRun]) -> dict:
    """Figure 20: the six outputs of rectilinear_motion.mdl, A solid and B dashed.

    Each run's acceleration is coloured by what limits it (B's dashed), and the intervals
    with the first run's front wheel up (front load <= 0) are shaded on the load panels. The
    axes hold every value of the corrected runs (shift spikes included); the published model's
    singular first instants (before :data:`PUBLISHED_START`) are left out of its ranges.
    """
    data, shapes = [], []
    for k, (label, run) in enumerate(runs.items()):
        colour, dash = COLOURS.get(label, "#444"), None if k == 0 else "dash"
        for i, (name, _, scale, _) in enumerate(PANELS, 1):
            if name == "acceleration":
                data.extend(_limit_traces(run, label, i, dash))
                continue
            data.append(_line(run.time, getattr(run, name) * scale, run_name(label, run),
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
        title["font"] = dict(size=12)
    t_end = float(max(run.time[-1] for run in runs.values()))
    for i, (name, _, scale, default) in enumerate(PANELS, 1):
        shown = [getattr(r, name)[(r.time >= PUBLISHED_START) | (r.variant != "published")] * scale
                 for r in runs.values()]
        lay[f"yaxis{_axis(i)}"]["range"] = axis_range(shown, default)
        lay[f"xaxis{_axis(i)}"]["range"] = [0, t_end]
        if i > 3:
            lay[f"xaxis{_axis(i)}"]["title"] = dict(text="time (s)")
        else:
            # Each column shares its time axis: the top row's tick labels repeat the bottom row's
            # (and cost a sixth of the figure's redraw).
            lay[f"xaxis{_axis(i)}"].update(matches=f"x{i + 3}", showticklabels=False)
    return _figure(data, lay)


def published_flags(run: AccelerationRun, setup) -> list[str]:
    """Where an as-published run breaks a limit the setup states (thesis errata, Thesis errata page)."""
    if run.variant != "published":
        return []
    out = []
    top, limit = float(np.max(run.engine_speed)) * 60 / (2 * math.pi), setup.engine.rev_limit * 60 / (2 * math.pi)
    if top > limit + 0.5:
        out.append(f"the engine reaches {top:,.0f} rpm, above the {limit:,.0f} rpm rev limit. The thesis's model "
                   f"has no rev limiter and continues the power curve's last piece above it (Thesis errata); "
                   f"the corrected model holds the limit.")
    return out


def _time_at(run: AccelerationRun, what: str, grid: np.ndarray) -> np.ndarray:
    """Time [s] at which the run first reaches each value of ``grid`` in distance [m] or speed [m/s]."""
    if what == "distance":
        x = np.r_[0.0, np.cumsum(np.diff(run.time) * 0.5 * (run.speed[1:] + run.speed[:-1]))]
    else:
        x = np.maximum.accumulate(run.speed)      # a shift's dip in speed does not count as reaching it twice
    first = np.r_[True, np.diff(x) > 0]
    return np.interp(grid, x[first], run.time[first], right=np.nan)


def difference_figure(runs: dict[str, AccelerationRun]) -> dict:
    """B - A: time difference [s] against distance [m] (left) and against speed [km/h] (right).

    Positive where B is behind. Each curve covers what both runs reach.
    """
    a, b = runs["A"], runs["B"]
    d_end = min(float(np.trapezoid(r.speed, r.time)) for r in (a, b))
    v_end = min(float(r.speed.max()) for r in (a, b))
    d = np.linspace(0.0, d_end, MAX_POINTS)
    v = np.linspace(0.0, v_end, MAX_POINTS)[1:]
    dt_d = _time_at(b, "distance", d) - _time_at(a, "distance", d)
    dt_v = _time_at(b, "speed", v) - _time_at(a, "speed", v)
    name = f"B - A: {b.setup_name} against {a.setup_name}"
    data = [_line(d, dt_d, name, COLOURS["B"], group="diff", decim=False),
            _line(v * MS_TO_KMH, dt_v, name, COLOURS["B"], group="diff", show=False, axis=2, decim=False)]
    zero = [dict(type="line", xref=f"x{_axis(i)} domain", yref=f"y{_axis(i)}", x0=0, x1=1, y0=0, y1=0,
                 line=dict(color="#444", width=1)) for i in (1, 2)]
    lay = _layout("Time difference B - A (above zero: B is behind)", 400,
                  (1, 2, ("against distance", "against speed"), 0.1, 0.1), shapes=zero)
    lay["xaxis"]["title"] = dict(text="distance (m)")
    lay["xaxis2"]["title"] = dict(text="speed (km/h)")
    _set_axes(lay, 2, yaxis=dict(title=dict(text="time B - A (s)")))
    return _figure(data, lay)


def two_gears_figure(runs: dict[str, AccelerationRun]) -> dict:
    """Figure 21: speed and acceleration of the same machine in two gears.

    Labels are ``"gear N"`` (colour per gear) or ``"B: gear N"``, drawn dashed for setup B.
    """
    data = []
    for label, run in runs.items():
        col = gear_colour(int(label.split()[-1]))
        dash = "dash" if label.startswith("B: ") else None
        data.append(_line(run.time, run.speed * MS_TO_KMH, label, col, dash=dash, axis=1))
        data.append(_line(run.time, run.acceleration, label, col, dash=dash, show=False, axis=2))
    lay = _layout("Acceleration in two gears (Figure 21)", 380,
                  (1, 2, ("speed (km/h)", "acceleration (m/s²)"), 0.1, 0.1))
    lay["yaxis"]["range"] = [0, 300]
    lay["yaxis2"]["range"] = [0, 15]
    _set_axes(lay, 2, xaxis=dict(title=dict(text="time (s)")))
    return _figure(data, lay)


# ---------------------------------------------------------------- gearing

def gearing_figure(tables: dict, curves: dict, rev_limit_rpm: float) -> dict:
    """Road speed per gear against engine speed (left) and thrust per gear against speed (right).

    One figure, so that the browser draws both panels in one pass. One colour per gear
    (:func:`gear_colour`), setup B dashed; speed is drawn up to the rev limit; thrust comes with
    drag + rolling resistance, the wheelie and traction limits and, dotted, the best shift points.
    The legend lists each gear once per setup; a gear's two lines toggle together.
    """
    rpm = np.array([0.0, rev_limit_rpm])
    data, shapes = [], []
    for k, label in enumerate(tables):
        dash = None if k == 0 else "dash"
        data += [_line(rpm, v10k * rpm / 10000 * MS_TO_KMH, f"{label} gear {g}", gear_colour(g), dash=dash,
                       group=f"{label} gear {g}", show=False, decim=False)
                 for g, v10k in zip(tables[label].gear, tables[label].speed_at_10000_rpm)]
        c = curves[label]
        v = c.speed * KMH
        for g in range(c.thrust.shape[0]):
            data.append(_line(v, np.where(c.in_range[g], c.thrust[g], np.nan), f"{label} gear {g + 1}",
                              gear_colour(g + 1), dash=dash, group=f"{label} gear {g + 1}", width=1.8, axis=2,
                              decim=False))
        data.append(_line(v, c.resistance, f"{label} drag + rolling", "black", dash=dash, axis=2, decim=False))
        data.append(_line(v[[0, -1]], [c.wheelie_limit] * 2, f"{label} wheelie limit", LIMIT_COLOURS["wheelie"],
                          dash="dot", axis=2, decim=False))
        if math.isfinite(c.traction_limit):
            data.append(_line(v[[0, -1]], [c.traction_limit] * 2, f"{label} traction limit",
                              LIMIT_COLOURS["traction"], dash="dot", axis=2, decim=False))
        shapes += [dict(type="line", xref="x2", yref="y2 domain", x0=vs * MS_TO_KMH, x1=vs * MS_TO_KMH, y0=0, y1=1,
                        line=dict(color="#999", width=1, dash="dot")) for vs in c.shift_speed]
    lay = _layout("Speed and thrust per gear (dotted verticals: best shift points)", 460,
                  (1, 2, ("road speed per gear", "thrust at the rear wheel"), 0.08, 0.1), hovermode="closest",
                  legend=_SIDE_LEGEND, margin=dict(l=50, r=20, t=80, b=50), shapes=shapes)
    # Narrow: the legend goes under the stacked panels (beside them it would take half the width).
    lay["meta"]["narrow"][0]["layout"]["legend"] = dict(orientation="h", x=0, y=0, yref="container",
                                                        yanchor="bottom")
    lay["xaxis"]["title"] = dict(text="engine speed (rpm)")
    lay["yaxis"]["title"] = dict(text="speed (km/h)")
    lay["xaxis2"]["title"] = dict(text="speed (km/h)")
    lay["yaxis2"].update(title=dict(text="thrust (N)"), range=[0, 4000])
    return _figure(data, lay)


#: What the sprocket grid can score: label, unit, display scale, printf format, whether lower is better.
GRID_METRICS = {"time_0_100": ("0-100 km/h time", "s", 1.0, "%.2f", True),
                "time_0_200": ("0-200 km/h time", "s", 1.0, "%.2f", True),
                "time_quarter_mile": ("1/4 mile time", "s", 1.0, "%.2f", True),
                "top_speed": ("top speed", "km/h", MS_TO_KMH, "%.1f", False)}


def best_cells(grid: dict, metric: str) -> list[tuple[int, int]]:
    """(front, rear) teeth of the best cells, compared at the precision the heatmap shows; all ties."""
    _, _, scale, fmt, lower = GRID_METRICS[metric]
    z = np.asarray(grid[metric], dtype=float) * scale
    if not np.isfinite(z).any():
        return []
    shown = np.round(z, int(fmt[2]))
    best = np.nanmin(shown) if lower else np.nanmax(shown)
    i, j = np.nonzero(shown == best)
    return [(int(grid["front"][a, b]), int(grid["rear"][a, b])) for a, b in zip(i, j)]


def heatmap_figure(grid: dict, metric: str) -> dict:
    """Front x rear sprocket heatmap of one of :data:`GRID_METRICS`; the best cells ringed and named."""
    label, unit, scale, fmt, lower = GRID_METRICS[metric]
    z = np.asarray(grid[metric], dtype=float) * scale
    text = np.where(np.isfinite(z), np.char.mod(fmt, np.nan_to_num(z)), "not reached")
    fronts, rears = grid["front"][:, 0], grid["rear"][0]
    best = best_cells(grid, metric)
    better = "lower is better" if lower else "higher is better"
    if best:
        value = fmt % (np.nanmin(z) if lower else np.nanmax(z))
        pairs = ", ".join(f"{f}/{r}" for f, r in best[:4]) + (f" and {len(best) - 4} more" if len(best) > 4 else "")
        title = f"Sprocket grid: {label} ({unit}), {better}<br>Best: {pairs} (front/rear), {value} {unit}"
    else:
        title = f"Sprocket grid: {label} ({unit}), {better}<br>No pair reaches it"
    # Readable at the sliders' full range (7 x 19 cells): the cell text shrinks with the number of columns.
    size = 11 if len(rears) <= 10 else 9
    data = [dict(type="heatmap", z=z, x=rears, y=fronts, text=text, texttemplate="%{text}",
                 textfont=dict(size=size), colorscale="Viridis", reversescale=lower,
                 colorbar=dict(title=dict(text=f"{unit}, {better}", side="right")),
                 hovertemplate="front %{y} / rear %{x}: %{text}<extra></extra>")]
    data.append(dict(type="scatter", x=[r for _, r in best], y=[f for f, _ in best], mode="markers",
                     name="best", showlegend=False, hoverinfo="skip",
                     marker=dict(symbol="square-open", size=26 if size == 11 else 20, color="#ff1493",
                                 line=dict(width=3, color="#ff1493"))))
    lay = _layout(title, 480, hovermode="closest", margin=dict(l=60, r=20, t=90, b=60),
                  xaxis=dict(title=dict(text="rear sprocket (teeth)"), tickmode="linear", dtick=1,
                             tick0=int(rears[0])),
                  yaxis=dict(title=dict(text="front sprocket (teeth)"), tickmode="linear", dtick=1,
                             tick0=int(fronts[0])))
    lay["title"]["font"] = dict(size=14)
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
    data = (_steer_traces(results, "radius", 1.0, 1) + _steer_traces(results, "speed", MS_TO_KMH, 2)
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


#: What the roll sweep can draw: result attribute -> (name on screen, unit, scale from SI).
ROLL_QUANTITIES = {"torque": ("handlebar torque", "N m", 1.0), "speed": ("speed", "km/h", MS_TO_KMH),
                   "radius": ("turn radius R_cr", "m", 1.0), "front_load": ("front load N_f", "N", 1.0),
                   "rear_load": ("rear load N_r", "N", 1.0), "front_lateral": ("front lateral force F_sf", "N", 1.0),
                   "rear_lateral": ("rear lateral force F_sr", "N", 1.0), "thrust": ("thrust S", "N", 1.0)}


def roll_family_figure(result, attr: str = "torque") -> dict:
    """A family of curves against steer, one per roll angle (rows of a grid result), in display units."""
    name, unit, scale = ROLL_QUANTITIES[attr]
    rolls = np.asarray(result.roll)[:, 0] * DEG
    steer = np.asarray(result.steer)[0] * DEG
    values = np.asarray(getattr(result, attr)) * scale
    data = [dict(type="scatter", x=steer, y=values[i], mode="lines", name=f"roll {r:.0f} deg")
            for i, r in enumerate(rolls)]
    label = f"{name} ({unit})"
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
