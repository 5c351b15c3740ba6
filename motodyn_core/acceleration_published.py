"""The thesis's acceleration model as printed: rectilinear_motion.mdl in one gear (thesis 1.2-1.8).

Thrust F = P/V from V(0) = 0.01 m/s in one gear, rolling resistance f_w m g, drag
1/2 rho C_D A V^2, loads of Table 4, on the thesis's Table 5 machine
(:class:`motodyn_core.setup.Published`). Integrated with scipy's adaptive DOP853, because the
singular start makes fixed-step results depend on the step (docs/model/rectilinear.md 2).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from . import acceleration as acc
from .acceleration import LIMITS, AccelerationOptions, AccelerationRun
from .driveline import engine_nodes, engine_power, power_curve_end
from .errors import ValidationError
from .setup import Setup

__all__ = ["simulate_published", "published_top_speed", "V0_PUBLISHED"]

#: Initial speed of the Simulink model (thesis 1.3). [m/s]
V0_PUBLISHED = 0.01


def _ratio(setup: Setup, gear: int) -> float:
    return setup.transmission.overall_ratio(gear) / acc.body_of(setup, "published").rolling_radius


def published_top_speed(setup: Setup, gear: int) -> float:
    """Speed at which the published model's acceleration first reaches zero in ``gear``. [m/s]

    Parameters
    ----------
    setup : Setup
        Its Table 5 values (``setup.published``), engine and transmission.
    gear : int
        1-based. [-]

    Returns
    -------
    float
        The first root above V(0) = 0.01 m/s of P(V ratio)/V - 1/2 rho C_D A V^2 - f_w m g: the
        speed the run tends to and never passes (docs/model/rectilinear.md 2.3). [m/s]

    Raises
    ------
    ValidationError
        When that speed lies above the power curve's last breakpoint and the curve's last piece
        does not fall (the continuation would give power without bound), or when the engine
        gives no thrust at 0.01 m/s.
    """
    acc.check_gear(setup, gear)
    v, q = setup.vehicle, acc.body_of(setup, "published")
    ratio = _ratio(setup, gear)
    end = power_curve_end(setup.engine)
    x_last = setup.engine.speeds[-1]
    v_hi = (end if math.isfinite(end) else x_last) / ratio

    def accel(speed):
        return (engine_power(setup.engine, speed * ratio) / speed - acc.road_load(v, q.mass, speed)) / q.mass

    if accel(np.array([[V0_PUBLISHED]]))[0, 0] <= 0.0:
        raise ValidationError(f"engine.powers: the published model starts at {V0_PUBLISHED} m/s, where "
                              f"this engine gives no thrust in gear {gear}", field="engine.powers",
                              value=list(setup.engine.powers), unit="W")
    nodes = engine_nodes(setup.engine)[None, :] / ratio
    root, found = acc.first_root(accel, np.array([V0_PUBLISHED]), np.array([max(v_hi, V0_PUBLISHED)]), nodes)
    if not found[0]:
        raise acc.curve_end_error(setup.engine, gear, "published")
    return float(root[0])


def simulate_published(setup: Setup, gear: int, *, duration: float = 30.0, time_step: float = 0.01,
                       rtol: float = 1e-9, atol: float = 1e-9) -> AccelerationRun:
    """The thesis's rectilinear_motion.mdl in one gear (docs/model/rectilinear.md 2).

    m dV/dt = P(omega)/V - 1/2 rho C_D A V^2 - f_w m g, omega = V/r * i_gear * i_primary
    * i_final, V(0) = 0.01 m/s; loads N_f = m g (b + 0.01 h)/p - S h/p, N_r = m g - N_f
    (Table 4, b from the rear contact), with m, h, b, r of Table 5.

    Parameters
    ----------
    setup : Setup
    gear : int
        Selected gear, 1-based (Table 2's "(39/15)_Gear" is a typo for this gear's ratio). [-]
    duration : float, default 30
        Stop time of the thesis (1.7). [s]
    time_step : float, default 0.01
        Output interval of the thesis's To-workspace blocks. [s]
    rtol, atol : float
        Tolerances of scipy's DOP853; the defaults are converged (see tests). [-], [m/s]

    Returns
    -------
    AccelerationRun
        With ``variant="published"``; ``limit`` is ``"power"`` or ``"drag_equilibrium"``;
        ``top_speed`` is :func:`published_top_speed`, which the run approaches and never passes.

    Raises
    ------
    ValidationError
        For a gear that does not exist, and as :func:`published_top_speed`.
    """
    acc.check_gear(setup, gear)
    AccelerationOptions.all_off(duration=duration, time_step=time_step)   # checks both
    top = published_top_speed(setup, gear)
    v, q, eng = setup.vehicle, acc.body_of(setup, "published"), setup.engine
    ratio = _ratio(setup, gear)
    m, k_drag, rolling = q.mass, 0.5 * v.air_density * v.drag_area, v.rolling_coefficient * q.mass * v.gravity
    xs = np.asarray(eng.speeds)
    ps = np.asarray(eng.powers)
    hi_slope = (ps[-1] - ps[-2]) / (xs[-1] - xs[-2])
    x_first, p_first = float(xs[0]), float(ps[0])
    x_last, p_last = float(xs[-1]), float(ps[-1])

    # A scalar twin of engine_power (the same three rules): the integrator calls this thousands
    # of times, and numpy's per-call overhead on one value would double the run time.
    def rhs(_t, y):
        speed = y[0]
        w = speed * ratio
        if w > x_last:
            p = max(p_last + hi_slope * (w - x_last), 0.0)
        elif w < x_first:
            p = p_first * w / x_first
        else:
            p = float(np.interp(w, xs, ps))
        return [(p / speed - k_drag * speed * speed - rolling) / m]

    t = acc.time_grid(duration, time_step)
    sol = solve_ivp(rhs, (0.0, t[-1]), [V0_PUBLISHED], method="DOP853", t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover - DOP853 does not fail on this smooth problem
        raise ValidationError(f"integration failed: {sol.message}")
    # The exact solution cannot cross the equilibrium it approaches; DOP853 may, by its error.
    speed = np.minimum(sol.y[0], top)
    s = engine_power(eng, speed * ratio) / speed
    accel = (s - acc.road_load(v, m, speed)) / m
    code = np.where(np.abs(accel) < acc.EQUILIBRIUM_ACCEL, LIMITS.index("drag_equilibrium"),
                    LIMITS.index("power"))
    mg = m * v.gravity
    front = acc.front_load(v, q, s, acc.TABLE4_ROLLING)
    return AccelerationRun(
        variant="published", setup_name=setup.name, options=None, time=t, speed=speed,
        acceleration=accel, drag=k_drag * speed ** 2, rolling_resistance=np.full(t.shape, rolling),
        engine_force=s, front_load=front, rear_load=mg - front, gear=np.full(t.shape, gear),
        engine_speed=speed * ratio, limit=np.asarray(LIMITS)[code], top_speed=top,
        top_speed_gear=gear, top_speed_engine_speed=top * ratio, top_speed_limit="drag_equilibrium")
