"""Figure builders of the Stability page: modes and responses in, Plotly figure dicts out; no streamlit.

As :mod:`motodyn_ui.figures`: display units at this edge only (km/h, Hz, degrees), plain figure
dicts, long series decimated. Setups are told apart by line dash (A solid, B dashed) and open
markers, because colour names the mode (weave, wobble, capsize, ...) or the coordinate (roll,
steer, yaw, lateral).
"""

from __future__ import annotations

import copy
import functools
import math

import numpy as np
from plotly.subplots import make_subplots

from .figures import DEG, MS_TO_KMH, NARROW, _figure, _layout, decimate_index

MODE_COLOURS = {"weave": "#1f77b4", "wobble": "#d62728", "capsize": "#2ca02c", "castering": "#9467bd"}
MODE_SYMBOLS = {"weave": "circle", "wobble": "diamond", "capsize": "square", "castering": "triangle-up"}
OTHER_COLOUR = "#9a9a9a"
COORD_COLOURS = {"roll": "#1f77b4", "steer": "#d62728", "yaw": "#2ca02c", "lateral": "#ff7f0e"}
STABLE_FILL = "rgba(44,160,44,0.10)"
#: Real parts below this are left off the locus's default view (tyre-lag roots reach -340 1/s). [1/s]
REAL_FLOOR = -20.0
#: Every how many speeds the complex plane has a marker coloured by speed, and the other roots a dot.
PLANE_EVERY, OTHER_EVERY = 8, 4


def _dash(k: int):
    return None if k == 0 else "dash"


@functools.lru_cache(maxsize=None)
def _locus_grid() -> dict:
    return make_subplots(rows=2, cols=2, specs=[[{}, {"rowspan": 2}], [{}, None]],
                         subplot_titles=["real part (1/s)", "complex plane (1/s)",
                                         "damped frequency (Hz)"],
                         horizontal_spacing=0.1, vertical_spacing=0.14,
                         column_widths=[0.55, 0.45]).layout.to_plotly_json()


def _named(modes) -> list[str]:
    return [r.name for r in modes.rules.rules]


def locus_figure(loci: dict, records: dict | None = None) -> dict:
    """Root locus: real part and frequency of every mode against speed, and the complex plane.

    Parameters
    ----------
    loci : dict
        {label: :class:`motodyn_core.stability.Modes`} on a speed grid [m/s]; the first is drawn
        solid, the second dashed with open markers.
    records : dict, optional
        {label: :func:`motodyn_core.tables.stability_record`}; the first label's critical speeds
        are marked by dotted verticals.

    Notes
    -----
    A weave below its birth speed is drawn as its larger real parent root. Unnamed modes (tyre
    lag, the fast steer root) are grey dots, numbered by modulus at each speed, so not joined.
    In the complex plane the colour is the speed and the symbol the mode; the lower half plane
    is the mirror image.
    """
    data, reals, imags = [], [], []
    first = next(iter(loci.values()))
    vmin, vmax = first.speeds[0] * MS_TO_KMH, first.speeds[-1] * MS_TO_KMH
    for k, (label, modes) in enumerate(loci.items()):
        v = modes.speeds * MS_TO_KMH
        for name in _named(modes):
            tr = modes.mode(name, real_pair=True)
            if not tr.present.any():
                continue
            col, group = MODE_COLOURS.get(name, "#444"), f"{label}: {name}"
            re = np.where(tr.present, tr.real, np.nan)
            osc = tr.present & ~tr.real_pair & (tr.eigenvalue.imag > 0)
            freq = np.where(osc, tr.frequency_hz, np.nan)
            im = np.where(tr.present, np.abs(tr.eigenvalue.imag), np.nan)
            reals.append(re)
            imags.append(im)
            line = dict(color=col, dash=_dash(k), width=2)
            data.append(dict(type="scatter", x=v, y=re, mode="lines", name=group, legendgroup=group,
                             line=line, xaxis="x", yaxis="y",
                             hovertemplate=f"{group}<br>%{{x:.0f}} km/h: %{{y:.3f}} 1/s<extra></extra>"))
            if np.isfinite(freq).any():
                data.append(dict(type="scatter", x=v, y=freq, mode="lines", name=group, legendgroup=group,
                                 showlegend=False, line=line, xaxis="x3", yaxis="y3",
                                 hovertemplate=f"{group}<br>%{{x:.0f}} km/h: %{{y:.2f}} Hz<extra></extra>"))
            # the branch as a line in the mode's colour, every PLANE_EVERY-th speed a marker coloured by speed:
            # a few dozen SVG markers instead of one per speed (the browser's drawing sets the latency)
            data.append(dict(type="scatter", x=re, y=im, mode="lines", name=group, legendgroup=group,
                             showlegend=False, xaxis="x2", yaxis="y2", line=line, hoverinfo="skip"))
            sym = MODE_SYMBOLS.get(name, "circle") + ("" if k == 0 else "-open")
            e = slice(None, None, PLANE_EVERY)
            data.append(dict(type="scatter", x=re[e], y=im[e], mode="markers", name=group,
                             legendgroup=group, showlegend=False, xaxis="x2", yaxis="y2",
                             marker=dict(color=v[e], coloraxis="coloraxis", symbol=sym, size=8),
                             customdata=v[e],
                             hovertemplate=f"{group}<br>%{{x:.3f}} %{{y:+.2f}}i 1/s at %{{customdata:.0f}} km/h"
                                           "<extra></extra>"))
        other = np.char.startswith(modes.labels, modes.rules.other) & (modes.eigenvalues.imag >= 0)
        if other.any():
            e = slice(None, None, OTHER_EVERY)
            rows, cols = np.nonzero(other[e])
            w = modes.eigenvalues[e][rows, cols]
            group = f"{label}: other modes (tyre lag, fast steer)"
            marker = dict(color=OTHER_COLOUR, size=3, symbol="circle" if k == 0 else "circle-open")
            data.append(dict(type="scatter", x=v[e][rows], y=w.real, mode="markers", name=group,
                             legendgroup=group, marker=marker, xaxis="x", yaxis="y",
                             hovertemplate=f"{group}<br>%{{x:.0f}} km/h: %{{y:.2f}} 1/s<extra></extra>"))
            osc = w.imag > 0
            data.append(dict(type="scatter", x=v[e][rows][osc], y=w.imag[osc] / (2 * math.pi), mode="markers",
                             name=group, legendgroup=group, showlegend=False, marker=marker, xaxis="x3",
                             yaxis="y3", hovertemplate=f"{group}<br>%{{x:.0f}} km/h: %{{y:.2f}} Hz<extra></extra>"))
    allre = np.concatenate(reals) if reals else np.zeros(1)
    allim = np.concatenate(imags) if imags else np.ones(1)
    lo = max(float(np.nanmin(allre)), REAL_FLOOR)
    hi = max(float(np.nanmax(allre)), 0.5)
    pad = 0.06 * (hi - lo)
    lo, hi = lo - pad, hi + pad
    top = float(np.nanmax(allim)) * 1.08 or 1.0
    shapes = [dict(type="rect", xref="x domain", x0=0, x1=1, yref="y", y0=lo, y1=0, fillcolor=STABLE_FILL,
                   line=dict(width=0), layer="below"),
              dict(type="rect", xref="x2", x0=lo, x1=0, yref="y2 domain", y0=0, y1=1, fillcolor=STABLE_FILL,
                   line=dict(width=0), layer="below"),
              dict(type="line", xref="x domain", x0=0, x1=1, yref="y", y0=0, y1=0,
                   line=dict(color="#555", width=1)),
              dict(type="line", xref="x2", x0=0, x1=0, yref="y2 domain", y0=0, y1=1,
                   line=dict(color="#555", width=1))]
    notes = [dict(xref="x domain", x=0.99, yref="y", y=lo, yanchor="bottom", xanchor="right", showarrow=False,
                  text="stable", font=dict(size=11, color="#2a7a2a")),
             dict(xref="x2", x=lo, yref="y2 domain", y=0.995, yanchor="top", xanchor="left", showarrow=False,
                  text="stable", font=dict(size=11, color="#2a7a2a"))]
    if records:
        rec = next(iter(records.values()))
        slot = 0
        for name, verb in (("weave", "stable"), ("capsize", "unstable"), ("wobble", "unstable")):
            s = rec.get(f"{name}_speed_kmh")
            if s is None or not vmin <= s <= vmax:
                continue
            for ax in ("x", "x3"):
                shapes.append(dict(type="line", xref=ax, x0=s, x1=s, yref=f"{ax.replace('x', 'y')} domain",
                                   y0=0, y1=1, line=dict(color=MODE_COLOURS[name], width=1, dash="dot")))
            # along the line, alternately from the top and the bottom: neighbours do not collide
            top_slot = slot % 2 == 0
            notes.append(dict(xref="x", x=s, yref="y domain", y=0.99 if top_slot else 0.01,
                              yanchor="top" if top_slot else "bottom", xanchor="left", textangle=-90,
                              showarrow=False, text=f"{name} {s:.0f} km/h",
                              hovertext=f"{name} becomes {verb} at {s:.1f} km/h",
                              font=dict(size=11, color=MODE_COLOURS[name]), bgcolor="rgba(255,255,255,0.7)"))
            slot += 1
    grid = copy.deepcopy(_locus_grid())
    lay = _layout("Root locus: every mode against speed", 620, hovermode="closest",
                  margin=dict(l=55, r=60, t=70, b=90))
    for key, axis in grid.items():
        if key.startswith(("xaxis", "yaxis")):
            lay.setdefault(key, {}).update(axis, ticklabeloverflow="allow")
    for a in grid["annotations"]:
        a["font"] = dict(size=13)
    lay["annotations"] = grid["annotations"] + notes
    lay["shapes"] = shapes
    lay["xaxis"].update(range=[vmin, vmax], matches="x3", showticklabels=False)
    lay["xaxis3"].update(range=[vmin, vmax], title=dict(text="speed (km/h)"))
    lay["yaxis"].update(range=[lo, hi], zeroline=False)
    lay["yaxis3"].update(rangemode="tozero")
    lay["xaxis2"].update(range=[lo, hi], title=dict(text="real part (1/s)"), zeroline=False)
    lay["yaxis2"].update(range=[0, top])
    lay["coloraxis"] = dict(colorscale="Viridis", cmin=vmin, cmax=vmax,
                            colorbar=dict(title=dict(text="km/h", side="top"), x=1.0, xanchor="left", y=0.5,
                                          len=0.7, thickness=10, tickfont=dict(size=10)))
    # On a phone the three panels stack (motodyn_ui.plot applies the patch below NARROW px)
    column = {"xaxis": (0.72, 1.0), "xaxis3": (0.40, 0.66), "xaxis2": (0.0, 0.30)}
    narrow = {"height": 1100, "margin": dict(l=55, r=60, t=70, b=150),
              "coloraxis": {"colorbar": dict(lay["coloraxis"]["colorbar"], y=0.15, len=0.3)}}   # merged one level deep
    for ax, (y0, y1) in column.items():
        narrow[ax] = {"domain": [0.0, 1.0], **({"showticklabels": True} if ax == "xaxis" else {})}
        narrow["y" + ax[1:]] = {"domain": [y0, y1]}
    titles = [dict(a, x=0.5, y=y1) for a, (y0, y1) in zip(grid["annotations"], [column["xaxis"], column["xaxis2"],
                                                                                column["xaxis3"]])]
    narrow["annotations"] = titles + notes
    lay.setdefault("meta", {}).setdefault("narrow", []).append({"below": NARROW, "layout": narrow})
    return _figure(data, lay)


def _shape_text(name: str, shape, wheelbase: float) -> list[str]:
    """Hover lines: magnitude per unit of the reference, phase lead in degrees."""
    ref = str(shape.reference[0])
    out = []
    for i, c in enumerate(shape.coordinates):
        m, ph = float(shape.magnitude[0, i]), float(shape.phase[0, i]) * DEG
        unit = "m" if shape.units[i] == "m" else "rad"
        out.append(f"{name}, {c}: {m:.3g} {unit} per rad of {ref}, phase {ph:+.0f} deg")
    return out


def shape_figure(shapes: dict, wheelbase: dict, speed_kmh: float) -> dict:
    """Mode shapes at one speed as phasors: one polar panel per mode, one arrow per coordinate.

    Parameters
    ----------
    shapes : dict
        {label: {mode name: :class:`motodyn_core.stability.ModeShape` at one speed}}.
    wheelbase : dict
        {label: wheelbase [m]}: lateral motion is drawn per wheelbase, so that it compares with
        the angles [rad].
    speed_kmh : float
        The speed, for the title. [km/h]

    Notes
    -----
    Arrow length: each coordinate's amplitude relative to the mode's largest (lateral divided by
    the wheelbase); angle: phase lead over the reference coordinate (roll for weave and capsize,
    steer for wobble and castering), counter-clockwise.
    """
    first = next(iter(shapes.values()))
    names = list(first)
    n = len(names)
    gap = 0.06
    width = (1 - gap * (n - 1)) / n
    data, notes = [], []
    lay = _layout(f"Mode shapes at {speed_kmh:.0f} km/h", 400, hovermode="closest",
                  margin=dict(l=30, r=30, t=120, b=70))
    for j, name in enumerate(names):
        pol = "polar" if j == 0 else f"polar{j + 1}"
        x0 = j * (width + gap)
        lay[pol] = dict(domain=dict(x=[x0, x0 + width], y=[0.0, 0.9]),
                        radialaxis=dict(range=[0, 1.05], showticklabels=False, ticks=""),
                        angularaxis=dict(direction="counterclockwise", rotation=0, tickmode="array",
                                         tickvals=[0, 90, 180, 270], ticktext=["0°", "+90°", "", "-90°"],
                                         tickfont=dict(size=10)))
        sh = first[name]
        lam = complex(sh.eigenvalue[0])
        if sh.present[0] and lam.imag != 0:
            title = f"{name}<br>{abs(lam.imag) / (2 * math.pi):.2f} Hz<br>damping {-lam.real / abs(lam):.2f}"
        elif sh.present[0]:
            title = f"{name}<br>real root<br>{lam.real:.2f} 1/s"
        else:
            title = f"{name}<br>absent at<br>this speed"
        notes.append(dict(xref="paper", yref="paper", x=x0 + width / 2, y=1.0, yanchor="bottom", xanchor="center",
                          showarrow=False, text=title, font=dict(size=12)))
        for k, (label, by_mode) in enumerate(shapes.items()):
            s = by_mode.get(name)
            if s is None or not s.present[0]:
                continue
            scale = np.array([wheelbase[label] if u == "m" else 1.0 for u in s.units])
            r = np.nan_to_num(s.magnitude[0] / scale)
            r = r / r.max() if r.max() > 0 else r
            text = _shape_text(name, s, wheelbase[label])
            for i, c in enumerate(s.coordinates):
                cname = "lateral / wheelbase" if s.units[i] == "m" else c
                group = cname if k == 0 else f"{label}: {cname}"
                data.append(dict(type="scatterpolar", r=[0.0, float(r[i])],
                                 theta=[0.0, float(np.nan_to_num(s.phase[0, i])) * DEG], mode="lines+markers",
                                 subplot=pol, name=group, legendgroup=group, showlegend=j == 0,
                                 line=dict(color=COORD_COLOURS.get(c, "#444"), width=3, dash=_dash(k)),
                                 marker=dict(size=[0, 9], color=COORD_COLOURS.get(c, "#444")),
                                 text=["", f"{label}: {text[i]}"], hoverinfo="text"))
    lay["annotations"] = notes
    # On a phone the panels stack, one per row (motodyn_ui.plot applies the patch below NARROW px)
    row = 1.0 / n
    narrow = {"height": 140 + 330 * n, "margin": dict(l=30, r=30, t=80, b=80)}
    for j in range(n):
        top = 1.0 - j * row
        narrow["polar" if j == 0 else f"polar{j + 1}"] = {"domain": {"x": [0.15, 0.85],
                                                                    "y": [top - row + 0.03, top - 0.15]}}
    narrow["annotations"] = [dict(a, x=0.5, y=1.0 - j * row - 0.10) for j, a in enumerate(notes)]
    lay.setdefault("meta", {}).setdefault("narrow", []).append({"below": NARROW, "layout": narrow})
    return _figure(data, lay)


def response_figure(responses: dict, duration: float) -> dict:
    """Roll, steer and yaw rate against time and the path seen from above, after a torque pulse.

    Positive is to the right throughout; the path runs up the chart (ahead) with its lateral
    scale exaggerated.

    Parameters
    ----------
    responses : dict
        {label: SteerResponse} (:func:`motodyn_core.sharp.steer_torque_response` or the bicycle's).
    duration : float
        Pulse length, shaded on the time panels. [s]
    """
    titles = ("roll (deg)", "steer (deg)", "yaw rate (deg/s)", "path from above (m)")
    data = []
    for k, (label, res) in enumerate(responses.items()):
        t = res.time
        for i, (y, unit) in enumerate(((res.roll * DEG, "deg"), (res.steer * DEG, "deg"),
                                       (res.yaw_rate * DEG, "deg/s")), 1):
            idx = decimate_index(y)
            data.append(dict(type="scatter", x=t[idx], y=y[idx], mode="lines", name=label, legendgroup=label,
                             showlegend=i == 1, xaxis=f"x{'' if i == 1 else i}", yaxis=f"y{'' if i == 1 else i}",
                             line=dict(color=["#1f77b4", "#d62728"][k % 2], dash=_dash(k)),
                             hovertemplate=f"{label}: %{{y:.3f}} {unit} at %{{x:.2f}} s<extra></extra>"))
        idx = decimate_index(res.y)
        data.append(dict(type="scatter", x=res.y[idx], y=res.x[idx], mode="lines", name=label, legendgroup=label,
                         showlegend=False, xaxis="x4", yaxis="y4", customdata=t[idx],
                         line=dict(color=["#1f77b4", "#d62728"][k % 2], dash=_dash(k)),
                         hovertemplate=f"{label}: %{{x:.2f}} m right, %{{y:.1f}} m ahead at %{{customdata:.2f}} s"
                                       "<extra></extra>"))
    lay = _layout("Response to a torque pulse", 600,
                  (2, 2, titles, 0.1, 0.16), hovermode="closest")
    for a in lay["annotations"]:
        a["font"] = dict(size=13)
    lay["shapes"] = [dict(type="rect", xref=f"x{'' if i == 1 else i}", x0=0, x1=duration,
                          yref=f"y{'' if i == 1 else i} domain", y0=0, y1=1, fillcolor="rgba(255,165,0,0.15)",
                          line=dict(width=0), layer="below") for i in (1, 2, 3)]
    lay["xaxis"].update(matches="x3", showticklabels=False)
    lay["xaxis2"].update(matches="x3", title=dict(text="time (s)"))
    lay["xaxis3"]["title"] = dict(text="time (s)")
    lay["xaxis4"]["title"] = dict(text="lateral (m)")
    return _figure(data, lay)


def countersteering_words(res, torque: float, duration: float) -> str:
    """What the response shows, in words: steer first one way, lean and turn the other way.

    Parameters
    ----------
    res : SteerResponse
        Response to a pulse from t = 0.
    torque : float
        Pulse amplitude, positive turns the handlebar right. [N m]
    duration : float
        Pulse length. [s]
    """
    if torque == 0:
        return "With no torque on the handlebar nothing moves: the machine runs straight."

    def side(x):
        return "right" if x > 0 else "left"

    t = res.time
    # the steer while the torque is on (afterwards the front wheel follows the lean)
    early = t <= max(duration, t[1])
    i = int(np.argmax(np.abs(res.steer[early])))
    steer0 = float(res.steer[i]) * DEG
    j = int(np.searchsorted(t, min(duration + 0.5, t[-1])))
    j = min(j, t.size - 1)
    roll1 = float(res.roll[j]) * DEG
    y_end = float(res.y[-1])
    text = (f"A torque of {abs(torque):.3g} N m for {duration:.2f} s turns the handlebar to the {side(torque)}: "
            f"the front wheel first steers {side(steer0)} ({abs(steer0):.2f} deg at {t[i]:.2f} s). "
            f"The machine then leans {side(roll1)} ({abs(roll1):.1f} deg at {t[j]:.1f} s) and its path ends "
            f"{abs(y_end):.1f} m to the {side(y_end)} after {t[-1]:.0f} s.")
    if side(steer0) == side(torque) and side(roll1) == side(y_end) != side(steer0):
        text += (f" That is **countersteering**: to go {side(y_end)} the rider briefly steers {side(steer0)}; the "
                 "tyres run out from under the mass centre, the machine falls into the lean, and the lean, not "
                 "the steer, turns it.")
    else:
        text += (" At this speed the response is not the countersteering pattern (steer one way, lean and turn "
                 "the other).")
    return text
