"""Figure builders of the setups page: a setup in, a Plotly figure dict out; no streamlit here.

Display units at this edge only: rpm, CV, N m (see :mod:`motodyn_ui.figures` for the figure dict).
"""

from __future__ import annotations

import numpy as np

from motodyn_core.rectilinear import engine_power
from motodyn_core.setup import CV, RPM, Engine

#: Lowest engine speed the torque is drawn from: torque P / omega has no meaning at 0 rpm. [rpm]
TORQUE_FROM_RPM = 1000.0
#: What the models do above the curve's last point, in the words the page shows.
ABOVE_LAST_POINT = ("Above the curve's last point the last segment continues (as published); the corrected "
                    "model cuts at the rev limit.")


def power_curve_figure(engine: Engine, title: str = "Full-throttle power and torque") -> dict:
    """Power [CV] and torque [N m] against engine speed [rpm], the part above the last point dashed.

    Parameters
    ----------
    engine : Engine
        The power curve (breakpoints [rad/s], [W]) and rev limit [rad/s] (thesis 1.3, Table 1).
    title : str
        Figure title.

    Returns
    -------
    dict
        A Plotly figure dict: power on the left axis, torque on the right one, the rev limit as
        a vertical line. Between the last breakpoint and the rev limit, where the models
        extrapolate (:func:`motodyn_core.rectilinear.engine_power`), the lines are dashed.
    """
    speeds, powers = np.asarray(engine.speeds), np.asarray(engine.powers)
    last, limit = speeds[-1], engine.rev_limit
    top = max(last, limit)
    inside = np.union1d(np.linspace(speeds[0], last, 200), speeds)   # the breakpoints exactly
    beyond = np.linspace(last, top, 50) if limit > last else np.empty(0)

    def torque(w):
        w = w[w >= TORQUE_FROM_RPM * RPM]
        return w / RPM, engine_power(engine, w) / w

    power_line = dict(color="#1f77b4", width=2)
    torque_line = dict(color="#ff7f0e", width=2)
    data = [dict(type="scatter", x=speeds / RPM, y=powers / CV, mode="lines+markers", name="power (CV)",
                 line=power_line, marker=dict(size=7), hovertemplate="%{x:.0f} rpm: %{y:.1f} CV<extra></extra>")]
    tx, ty = torque(inside)
    data.append(dict(type="scatter", x=tx, y=ty, mode="lines", name="torque (N m)", yaxis="y2", line=torque_line,
                     hovertemplate="%{x:.0f} rpm: %{y:.1f} N m<extra></extra>"))
    if beyond.size:
        data.append(dict(type="scatter", x=beyond / RPM, y=engine_power(engine, beyond) / CV, mode="lines",
                         name="above the last point (extrapolated)", line=dict(power_line, dash="dash"),
                         hovertemplate="%{x:.0f} rpm: %{y:.1f} CV (extrapolated)<extra></extra>"))
        bx, by = torque(beyond)
        data.append(dict(type="scatter", x=bx, y=by, mode="lines", yaxis="y2", showlegend=False,
                         line=dict(torque_line, dash="dash"),
                         hovertemplate="%{x:.0f} rpm: %{y:.1f} N m (extrapolated)<extra></extra>"))
    layout = dict(
        title=dict(text=title, font=dict(size=14)), height=340, hovermode="closest",
        margin=dict(l=55, r=60, t=50, b=90),
        legend=dict(orientation="h", yref="container", y=0, yanchor="bottom"),
        xaxis=dict(title=dict(text="engine speed (rpm)"), range=[0, top / RPM * 1.04]),
        yaxis=dict(title=dict(text="power (CV)"), rangemode="tozero"),
        yaxis2=dict(title=dict(text="torque (N m)"), overlaying="y", side="right", rangemode="tozero",
                    showgrid=False, tickformat=".0f"),
        shapes=[dict(type="line", xref="x", yref="paper", x0=limit / RPM, x1=limit / RPM, y0=0, y1=1,
                     line=dict(color="#7f7f7f", dash="dot"))],
        annotations=[dict(xref="x", yref="paper", x=limit / RPM, y=0.02, xanchor="right", yanchor="bottom",
                          showarrow=False, text=f"rev limit {limit / RPM:.0f} rpm ",
                          font=dict(size=11, color="#555"))])
    return {"data": data, "layout": layout}
