"""Figure builders: results in, Plotly figures out; no streamlit here.

Display units at this edge only (km/h, degrees, rpm). Long time series are
decimated by :func:`decimate` (min and max per bucket, so peaks survive),
because the browser's drawing, not the physics, sets the page's latency.
"""

from __future__ import annotations

import math

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from motodyn_core.rectilinear import AccelerationRun
from motodyn_core.setup import RPM
from motodyn_core.tyre import TyreSize

KMH = 3.6
DEG = 180.0 / math.pi
#: Points per trace after decimation (two per bucket).
MAX_POINTS = 500
COLOURS = {"A": "#1f77b4", "B": "#d62728"}
LIMIT_COLOURS = {"power": "#2ca02c", "clutch": "#9467bd", "traction": "#ff7f0e", "wheelie": "#d62728",
                 "rev_limiter": "#8c564b", "shifting": "#7f7f7f", "drag_equilibrium": "#17becf"}
_LAYOUT = dict(template="plotly_white", margin=dict(l=50, r=20, t=60, b=100),
               legend=dict(orientation="h", yref="container", y=0, yanchor="bottom"),
               hovermode="x unified")


def decimate(x, y, max_points: int = MAX_POINTS):
    """Keep the minimum and maximum of y in each of max_points/2 buckets of x.

    The first and last points and every bucket's extremes stay, so the plotted
    curve has the same peaks as the full one. Inputs shorter than ``max_points``
    are returned unchanged.
    """
    x = np.asarray(x)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n <= max_points:
        return x, y
    buckets = max_points // 2
    size = -(-n // buckets)
    grid = np.pad(y, (0, buckets * size - n), constant_values=np.nan).reshape(buckets, size)
    gap = np.isnan(grid)
    base = np.arange(buckets) * size
    i_min = base + np.argmin(np.where(gap, np.inf, grid), axis=1)
    i_max = base + np.argmax(np.where(gap, -np.inf, grid), axis=1)
    # A bucket of gaps keeps one of its NaN samples, so the plotted line keeps the gap.
    empty = gap.all(axis=1)
    i_min[empty] = base[empty]
    i_max[empty] = base[empty]
    idx = np.unique(np.concatenate([[0, n - 1], i_min, i_max]))
    idx = idx[idx < n]
    return x[idx], y[idx]


def _line(x, y, name, colour, *, dash=None, group=None, show=True, width=2, decim=True):
    if decim:
        x, y = decimate(x, y)
    return go.Scatter(x=x, y=y, name=name, mode="lines", legendgroup=group or name, showlegend=show,
                      line=dict(color=colour, dash=dash, width=width))


# ---------------------------------------------------------------- tyre

def tyre_section_figure(tyre: TyreSize, code: str) -> go.Figure:
    """The tyre's cross-section to scale: a torus of radius t = W/2 on the rim (mm)."""
    w, h, t = tyre.width * 1e3, tyre.height * 1e3, tyre.section_radius * 1e3
    yc = h - t   # centre of the section's circle above the rim line y = 0
    half = math.sqrt(t * t - yc * yc)   # the circle meets the rim line at x = +-half
    theta0 = math.atan2(-yc, half)
    theta = np.linspace(theta0, math.pi - theta0, 120)
    xs = t * np.cos(theta)
    ys = yc + t * np.sin(theta)
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=np.r_[xs, xs[0]], y=np.r_[ys, ys[0]], fill="toself", mode="lines",
                             name="tyre", line=dict(color="#333"), fillcolor="rgba(60,60,60,0.35)"))
    rim_w = 2 * half
    fig.add_shape(type="rect", x0=-rim_w / 2, x1=rim_w / 2, y0=-25, y1=0, fillcolor="#bbb",
                  line=dict(color="#888"))
    fig.add_annotation(x=0, y=h + 12, text=f"W = {w:.0f} mm", showarrow=False)
    fig.add_annotation(x=half + 30, y=h / 2, text=f"H = {h:.1f} mm", showarrow=False, xanchor="left")
    fig.add_annotation(x=0, y=yc, text=f"t = {t:.0f} mm", showarrow=False)
    fig.add_annotation(x=0, y=-12, text="rim", showarrow=False)
    lim = max(w, h * 2) * 0.75 + 40
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, title=f"Cross-section of {code} (to scale)",
                      showlegend=False, height=320)
    fig.update_xaxes(range=[-lim, lim], title="mm")
    fig.update_yaxes(range=[-40, h + 40], title="mm", scaleanchor="x", scaleratio=1)
    return fig


# ---------------------------------------------------------------- acceleration

#: Titles, units and axes of graphic.m (Figure 19).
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


def acceleration_figure(runs: dict[str, AccelerationRun]) -> go.Figure:
    """Figure 20: the six outputs of rectilinear_motion.mdl, A solid and B dashed.

    The acceleration of the first run is coloured by what limits it, and the
    intervals with its front wheel up (front load <= 0) are shaded on the load panels.
    """
    fig = make_subplots(rows=2, cols=3, subplot_titles=[p[1] for p in PANELS],
                        horizontal_spacing=0.07, vertical_spacing=0.14)
    first = True
    for label, run in runs.items():
        colour, dash = COLOURS.get(label, "#444"), None if first else "dash"
        for i, (name, _, scale, _) in enumerate(PANELS):
            r, c = divmod(i, 3)
            y = getattr(run, name) * scale
            if name == "acceleration" and first:
                for lim, col in LIMIT_COLOURS.items():
                    sel = run.limit == lim
                    if not sel.any():
                        continue
                    # Each limit's own samples, joined to their neighbours so no segment is lost.
                    show = sel | np.r_[sel[1:], False] | np.r_[False, sel[:-1]]
                    ys = np.where(show, y, np.nan)
                    tx, yx = decimate(run.time, ys)
                    fig.add_trace(go.Scatter(x=tx, y=yx, mode="lines", name=f"{label}: {lim.replace('_', ' ')}",
                                             legendgroup=f"limit-{lim}", line=dict(color=col, width=2.5)),
                                  row=r + 1, col=c + 1)
                continue
            fig.add_trace(_line(run.time, y, f"{label}: {run.setup_name} ({run.variant})", colour, dash=dash,
                                group=label, show=(i == 0)), row=r + 1, col=c + 1)
        if first:
            for t0, t1 in _intervals(run.time, run.front_load <= 1e-6):
                for col in (2, 3):
                    fig.add_vrect(x0=t0, x1=max(t1, t0 + 0.02), fillcolor="rgba(214,39,40,0.15)", line_width=0,
                                  row=2, col=col)
        first = False
    late = {name: [] for name, *_ in PANELS}
    for run in runs.values():
        sel = run.time >= 0.5
        for name, _, scale, _ in PANELS:
            late[name].append(getattr(run, name)[sel] * scale)
    for i, (name, _, _, (lo, hi)) in enumerate(PANELS):
        data = np.concatenate(late[name]) if late[name] else np.array([lo, hi])
        r, c = divmod(i, 3)
        top = max(hi, float(np.nanmax(data)) * 1.05)
        bottom = min(lo, float(np.nanmin(data)) * (1.05 if np.nanmin(data) < 0 else 0.95))
        fig.update_yaxes(range=[bottom, top], row=r + 1, col=c + 1)
        fig.update_xaxes(range=[0, float(max(run.time[-1] for run in runs.values()))], row=r + 1, col=c + 1,
                         title="time (s)" if r == 1 else None)
    fig.update_layout(**_LAYOUT, height=620, title="Outputs of the rectilinear motion model (Figure 20)")
    return fig


def two_gears_figure(runs: dict[str, AccelerationRun]) -> go.Figure:
    """Figure 21: speed and acceleration of the same machine in two gears."""
    fig = make_subplots(rows=1, cols=2, subplot_titles=["speed (Km/h)", "acceleration (m/s2)"])
    palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728"]
    for k, (label, run) in enumerate(runs.items()):
        col = palette[k % len(palette)]
        fig.add_trace(_line(run.time, run.speed * KMH, label, col, group=label), row=1, col=1)
        fig.add_trace(_line(run.time, run.acceleration, label, col, group=label, show=False), row=1, col=2)
    fig.update_yaxes(range=[0, 300], row=1, col=1)
    fig.update_yaxes(range=[0, 15], row=1, col=2)
    fig.update_xaxes(title="time (s)")
    fig.update_layout(**_LAYOUT, height=380, title="Acceleration in two gears (Figure 21)")
    return fig


# ---------------------------------------------------------------- gearing

def speed_per_gear_figure(tables: dict, rev_limit_rpm: float) -> go.Figure:
    """Road speed in each gear against engine speed, up to the rev limit."""
    fig = go.Figure()
    rpm = np.linspace(0, rev_limit_rpm, 40)
    for k, (label, table) in enumerate(tables.items()):
        for g, v10k in zip(table.gear, table.speed_at_10000_rpm):
            fig.add_trace(go.Scatter(x=rpm, y=v10k * rpm / 10000 * KMH, mode="lines", name=f"{label} gear {g}",
                                     legendgroup=label,
                                     line=dict(color=COLOURS.get(label), dash=None if k == 0 else "dash")))
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, height=420, title="Road speed per gear",
                      xaxis_title="engine speed (rpm)", yaxis_title="speed (km/h)")
    return fig


def thrust_figure(curves: dict) -> go.Figure:
    """Thrust per gear against speed, with drag + rolling resistance and the limits."""
    fig = go.Figure()
    for k, (label, c) in enumerate(curves.items()):
        dash = None if k == 0 else "dash"
        v = c.speed * KMH
        for g in range(c.thrust.shape[0]):
            y = np.where(c.in_range[g], c.thrust[g], np.nan)
            fig.add_trace(go.Scatter(x=v, y=y, mode="lines", name=f"{label} gear {g + 1}", legendgroup=label,
                                     line=dict(color=COLOURS.get(label), dash=dash, width=1.8)))
        fig.add_trace(go.Scatter(x=v, y=c.resistance, mode="lines", name=f"{label} drag + rolling",
                                 line=dict(color="black", dash=dash)))
        fig.add_trace(go.Scatter(x=[v[0], v[-1]], y=[c.wheelie_limit] * 2, mode="lines",
                                 name=f"{label} wheelie limit", line=dict(color="#d62728", dash="dot")))
        if math.isfinite(c.traction_limit):
            fig.add_trace(go.Scatter(x=[v[0], v[-1]], y=[c.traction_limit] * 2, mode="lines",
                                     name=f"{label} traction limit", line=dict(color="#ff7f0e", dash="dot")))
        for vs in c.shift_speed:
            fig.add_vline(x=vs * KMH, line=dict(color="#999", width=1, dash="dot"))
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, height=460,
                      title="Thrust per gear (dotted verticals: best shift points)",
                      xaxis_title="speed (km/h)", yaxis_title="thrust at the rear wheel (N)")
    fig.update_yaxes(range=[0, 4000])
    return fig


def heatmap_figure(grid: dict, metric: str) -> go.Figure:
    """Front x rear sprocket heatmap of ``"time_0_200"`` [s] or ``"top_speed"`` [km/h]."""
    z = grid[metric] * (KMH if metric == "top_speed" else 1.0)
    text = np.where(np.isfinite(z), np.char.mod("%.2f" if metric != "top_speed" else "%.1f",
                                                np.nan_to_num(z)), "not reached")
    title = "0-200 km/h time (s)" if metric == "time_0_200" else "top speed (km/h)"
    fig = go.Figure(go.Heatmap(z=z, x=grid["rear"][0], y=grid["front"][:, 0], text=text,
                               texttemplate="%{text}", colorscale="Viridis_r" if metric == "time_0_200" else "Viridis",
                               colorbar=dict(title=title), hovertemplate="front %{y} / rear %{x}: %{text}<extra></extra>"))
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, height=420, title=f"Sprocket grid: {title}",
                      xaxis_title="rear sprocket (teeth)", yaxis_title="front sprocket (teeth)")
    return fig


# ---------------------------------------------------------------- cornering

def _steer_traces(fig, results: dict, attr: str, scale: float, row=None, col=None, name_suffix=""):
    for k, (label, res) in enumerate(results.items()):
        x = np.ravel(res.steer) * DEG
        y = np.ravel(getattr(res, attr)) * scale
        tr = go.Scatter(x=x, y=y, mode="lines", name=f"{label}{name_suffix}", legendgroup=label,
                        showlegend=(row in (None, 1) and col in (None, 1)),
                        line=dict(color=COLOURS.get(label), dash=None if k == 0 else "dash"), connectgaps=False)
        if row is None:
            fig.add_trace(tr)
        else:
            fig.add_trace(tr, row=row, col=col)


def radius_speed_figure(results: dict) -> go.Figure:
    """Figure 29: turn radius and speed against steering angle."""
    fig = make_subplots(rows=1, cols=2, subplot_titles=["turn radius R_cr (m)", "speed (km/h)"])
    _steer_traces(fig, results, "radius", 1.0, 1, 1)
    _steer_traces(fig, results, "speed", KMH, 1, 2)
    fig.update_xaxes(title="steering angle (deg)")
    fig.update_layout(**_LAYOUT, height=380, title="Curvature and velocity (Figure 29)")
    return fig


def tyre_forces_figure(results: dict) -> go.Figure:
    """Figure 31: vertical loads and lateral forces of both tyres against steer."""
    names = [("front_load", "Front load N_f (N)"), ("rear_load", "Rear load N_r (N)"),
             ("front_lateral", "Front lateral force F_sf (N)"), ("rear_lateral", "Rear lateral force F_sr (N)")]
    fig = make_subplots(rows=2, cols=2, subplot_titles=[n[1] for n in names], vertical_spacing=0.16)
    for i, (attr, _) in enumerate(names):
        _steer_traces(fig, results, attr, 1.0, i // 2 + 1, i % 2 + 1)
    fig.update_xaxes(title="steering angle (deg)", row=2)
    fig.update_layout(**_LAYOUT, height=560, title="Forces acting in the tyres (Figure 31)")
    return fig


def thrust_steer_figure(results: dict) -> go.Figure:
    """Figure 32: the thrust that holds the speed, against steer."""
    fig = go.Figure()
    _steer_traces(fig, results, "thrust", 1.0)
    fig.update_layout(**_LAYOUT, height=360, title="Motorcycle thrust (Figure 32)",
                      xaxis_title="steering angle (deg)", yaxis_title="thrust S (N)")
    return fig


def torque_figure(results: dict) -> go.Figure:
    """Figure 33: handlebar torque against steer, with the corrected model's parts."""
    fig = go.Figure()
    _steer_traces(fig, results, "torque", 1.0, name_suffix=": torque")
    first_label, first = next(iter(results.items()))
    if first.variant == "corrected":
        for attr, col in (("torque_tyre", "#2ca02c"), ("torque_gyro", "#9467bd"),
                          ("torque_weight", "#8c564b"), ("torque_centrifugal", "#17becf")):
            fig.add_trace(go.Scatter(x=np.ravel(first.steer) * DEG, y=np.ravel(getattr(first, attr)),
                                     mode="lines", name=f"{first_label}: {attr.split('_')[1]} part",
                                     line=dict(color=col, dash="dot", width=1.5)))
    fig.update_layout(**_LAYOUT, height=400, title="Torque in the handlebar (Figure 33)",
                      xaxis_title="steering angle (deg)", yaxis_title="torque (N m)")
    return fig


def roll_family_figure(result, attr: str = "torque", label: str = "torque (N m)") -> go.Figure:
    """A family of curves against steer, one per roll angle (rows of a grid result)."""
    fig = go.Figure()
    rolls = np.asarray(result.roll)[:, 0] * DEG
    steer = np.asarray(result.steer)[0] * DEG
    values = np.asarray(getattr(result, attr))
    for i, r in enumerate(rolls):
        fig.add_trace(go.Scatter(x=steer, y=values[i], mode="lines", name=f"roll {r:.0f} deg"))
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, height=400, title=f"Roll sweep: {label}",
                      xaxis_title="steering angle (deg)", yaxis_title=label)
    return fig


def roll_angle_figure(ideal_deg, curves: dict) -> go.Figure:
    """Figures 26-27: motorcycle roll against ideal roll for several tyres or CG heights."""
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=ideal_deg, y=ideal_deg, mode="lines", name="thin tyre (ideal)",
                             line=dict(color="black", dash="dot")))
    for name, roll in curves.items():
        fig.add_trace(go.Scatter(x=ideal_deg, y=np.asarray(roll) * DEG, mode="lines", name=name))
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, height=380,
                      title="Roll angle with tyre width and centre of gravity (Figures 26-27)",
                      xaxis_title="ideal roll angle (deg)", yaxis_title="motorcycle roll angle (deg)")
    return fig


def riding_style_figure(styles: dict) -> go.Figure:
    """Figure 28: the motorcycle's roll for the same turn in each riding style."""
    names = list(styles)
    vals = [styles[n] * DEG for n in names]
    fig = go.Figure(go.Bar(x=names, y=vals, text=[f"{v:.1f} deg" for v in vals], textposition="outside",
                           marker_color=["#1f77b4", "#d62728", "#2ca02c", "#9467bd"][:len(names)]))
    fig.update_layout(**{**_LAYOUT, "hovermode": "closest"}, height=360, title="Driving style (Figure 28)",
                      yaxis_title="motorcycle roll angle (deg)", yaxis_range=[0, max(vals) * 1.2])
    return fig
