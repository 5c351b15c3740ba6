"""Engine and driveline: power curve, ratios, thrust at the rear contact, best shift points.

The physics every rectilinear model and the gearing analysis share (thesis 1.3, Tables 1-2;
docs/model/rectilinear.md 2). Nothing here knows the machine's mass or the air: that is the
motion equation's business (:mod:`motodyn_core.acceleration`).
"""

from __future__ import annotations

import math

import numpy as np

from .setup import Engine, Transmission

__all__ = ["engine_power", "power_curve_end", "engine_nodes", "overall_ratios", "wheel_thrust",
           "best_shift_speeds"]


def power_curve_end(engine: Engine) -> float:
    """Engine speed where the power curve, continued above its last breakpoint, reaches zero. [rad/s]

    Parameters
    ----------
    engine : Engine
        The power curve.

    Returns
    -------
    float
        The zero of the last piece continued when that piece falls (Table 1: 340 - 0.02 rpm CV,
        zero at 17000 rpm); ``math.inf`` when it is flat or rises, so the curve says nothing
        about the engine above its last breakpoint. [rad/s]
    """
    xs, ps = engine.speeds, engine.powers
    slope = (ps[-1] - ps[-2]) / (xs[-1] - xs[-2])
    return xs[-1] - ps[-1] / slope if slope < 0.0 else math.inf


def engine_power(engine: Engine, omega):
    """Full-throttle engine power, linear between the breakpoints (thesis 1.3, Table 1).

    Parameters
    ----------
    engine : Engine
        The power curve.
    omega : array_like
        Engine speed, at least 0. [rad/s]

    Returns
    -------
    float or ndarray
        Power, of omega's shape, never negative. [W]

    Notes
    -----
    Outside the breakpoints (docs/model/rectilinear.md 2.2): below the first breakpoint the torque
    there is held, P = P_0 omega / omega_0; above the last breakpoint the last piece continues,
    which the thesis needs (its second gear settles near 14300 rpm on Table 1, which ends at
    11000 rpm), down to zero power at :func:`power_curve_end` and zero beyond. A rising last
    piece continues without bound here; the models refuse to run an engine there
    (docs/model/rectilinear.md 2.2).
    """
    w = np.asarray(omega, dtype=float)
    xs = np.asarray(engine.speeds)
    ps = np.asarray(engine.powers)
    hi_slope = (ps[-1] - ps[-2]) / (xs[-1] - xs[-2])
    p = np.interp(w, xs, ps)
    p = np.where(w > xs[-1], ps[-1] + hi_slope * (w - xs[-1]), p)
    if xs[0] > 0.0:
        p = np.where(w < xs[0], ps[0] * w / xs[0], p)
    p = np.maximum(p, 0.0)
    return float(p) if p.ndim == 0 else p


def engine_nodes(engine: Engine) -> np.ndarray:
    """Engine speeds where the power curve changes its formula: breakpoints and the zero of its end. [rad/s]

    Parameters
    ----------
    engine : Engine
        The power curve.

    Returns
    -------
    ndarray, shape (n,)
        Increasing engine speeds. Between two nodes the power is linear in omega, so the motion
        equation's V a(V) is concave there (docs/model/rectilinear.md 2.3). [rad/s]
    """
    end = power_curve_end(engine)
    nodes = list(engine.speeds)
    if math.isfinite(end):
        nodes.append(end)
    return np.asarray(nodes)


def overall_ratios(transmission: Transmission, rolling_radius: float, final_ratio=None) -> np.ndarray:
    """Engine speed per road speed in each gear, omega / V (thesis Table 2). [rad/m]

    Parameters
    ----------
    transmission : Transmission
        Gears and primary drive; its own final drive unless ``final_ratio`` is given.
    rolling_radius : float
        Rear wheel's rolling radius. [m]
    final_ratio : array_like, optional
        Final drive ratios (rear / front sprocket) to use instead. [-]

    Returns
    -------
    ndarray, shape (gears,) or final_ratio's shape + (gears,)
        omega = V * ratio, i_gear i_primary i_final / r. [rad/m]
    """
    final = transmission.final_ratio if final_ratio is None else np.asarray(final_ratio, dtype=float)
    return (np.asarray(transmission.gear_ratios) * transmission.primary_ratio
            * np.expand_dims(final, -1) / rolling_radius)


def wheel_thrust(engine: Engine, speed, ratio, *, efficiency: float = 1.0, launch_speed=None):
    """Driving force at the rear contact at full throttle, before any traction or wheelie limit.

    Parameters
    ----------
    engine : Engine
        The power curve.
    speed : array_like
        Road speed, positive. [m/s]
    ratio : array_like
        omega / V of the engaged gear (:func:`overall_ratios`), broadcast with speed. [rad/m]
    efficiency : float, default 1
        Driveline efficiency eta. [-]
    launch_speed : float or array_like, optional
        With a slipping clutch the engine is held at this speed while the wheel turns slower,
        and the thrust is the engine torque through the gearing; broadcast with speed, 0 or
        None where the clutch is engaged. [rad/s]

    Returns
    -------
    thrust : ndarray
        S = eta P(omega) / V, or eta P(omega_L) ratio / omega_L while the clutch slips. [N]
    engine_speed : ndarray
        omega = V ratio, or omega_L while the clutch slips. [rad/s]
    slipping : ndarray of bool
        Where the clutch slips.
    """
    v = np.asarray(speed, dtype=float)
    w = v * ratio
    slipping = np.zeros(w.shape, bool) if launch_speed is None else w < launch_speed
    w_engine = np.where(slipping, launch_speed if launch_speed is not None else 0.0, w)
    power = engine_power(engine, w_engine) * efficiency
    with np.errstate(divide="ignore", invalid="ignore"):
        thrust = np.where(slipping, power / w_engine * ratio, power / np.maximum(v, 1e-300))
    return thrust, w_engine, slipping


def best_shift_speeds(engine: Engine, ratios, top_engine_speed: float, shift_speed=None) -> np.ndarray:
    """Road speed of the upshift out of each gear but the last. [m/s]

    Parameters
    ----------
    engine : Engine
        The power curve.
    ratios : array_like, shape (rows, gears)
        omega / V per gear (:func:`overall_ratios`). [rad/m]
    top_engine_speed : float
        Latest shift: the rev limit. [rad/s]
    shift_speed : float, optional
        Shift at this engine speed instead of the best point. [rad/s]

    Returns
    -------
    ndarray, shape (rows, gears - 1)
        By default where the next gear's engine thrust P/V first reaches this gear's (the
        crossing of the thrust curves, resolved to 0.18 % of the speed at ``top_engine_speed``),
        at the latest at ``top_engine_speed``; else ``shift_speed / ratio``. [m/s]
    """
    r = np.asarray(ratios, dtype=float)
    if shift_speed is not None:
        return shift_speed / r[:, :-1]
    v_cap = top_engine_speed / r[:, :-1, None]
    grid = v_cap * np.linspace(0.3, 1.0, 400)
    this = engine_power(engine, grid * r[:, :-1, None]) / grid
    nxt = engine_power(engine, grid * r[:, 1:, None]) / grid
    better = nxt >= this
    j = np.argmax(better, axis=-1)
    hit = np.take_along_axis(grid, j[..., None], axis=-1)[..., 0]
    return np.where(better.any(axis=-1), hit, v_cap[..., 0])
