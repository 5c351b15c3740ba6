"""Gearing analysis: speeds, thrust per gear, sprocket changes and sprocket grids.

Built on the driveline (:mod:`motodyn_core.driveline`, thesis Table 2: omega_engine = V / r *
i_gear * i_primary * i_final) and the corrected acceleration model
(:mod:`motodyn_core.acceleration_corrected`), on the consistent machine
(:mod:`motodyn_core.machine`: the rolling radius is the rear tyre code's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._results import array_equality
from .acceleration import AccelerationOptions, body_of, road_load, traction_threshold, wheelie_threshold
from .acceleration_corrected import gear_top_speeds, simulate_corrected_batch
from .driveline import best_shift_speeds, overall_ratios, wheel_thrust
from .errors import ValidationError
from .setup import Setup
from .units import RPM

__all__ = ["GearingTable", "ThrustCurves", "SprocketChange", "gearing_table", "road_speed",
           "thrust_curves", "sprocket_change", "sprocket_grid"]


def _ratios(setup: Setup) -> np.ndarray:
    """omega_engine / V for each gear on the consistent machine, shape (gears,). [rad/m]"""
    return overall_ratios(setup.transmission, body_of(setup, "corrected").rolling_radius)


def road_speed(setup: Setup, engine_speed) -> np.ndarray:
    """Road speed in every gear at the given engine speeds.

    Parameters
    ----------
    setup : Setup
    engine_speed : array_like
        Engine speed. [rad/s]

    Returns
    -------
    ndarray, shape (gears,) + shape of engine_speed
        Road speed. [m/s]
    """
    w = np.asarray(engine_speed, dtype=float)
    r = _ratios(setup)
    return w[None, ...] / r.reshape((-1,) + (1,) * w.ndim)


@array_equality
@dataclass(frozen=True)
class GearingTable:
    """Per-gear figures of a setup; every array has shape (gears,).

    Attributes
    ----------
    gear : ndarray of int
    gear_ratio, overall_ratio : ndarray
        Gearbox ratio, and engine revolutions per wheel revolution. [-]
    speed_at_10000_rpm, speed_at_rev_limit : ndarray [m/s]
    top_speed : ndarray
        Speed the gear settles at, full throttle: drag equilibrium or rev limit. [m/s]
    rev_limited : ndarray of bool
    shift_speed : ndarray
        Road speed of the upshift out of each gear (NaN-free: the last gear's is
        its top speed). [m/s]
    engine_speed_after_shift : ndarray
        Engine speed in the next gear right after the shift; the last gear's is its
        own engine speed at top speed. [rad/s]
    engine_speed_drop : ndarray
        Engine speed lost at the shift out of each gear (0 for the last). [rad/s]
    """

    gear: np.ndarray
    gear_ratio: np.ndarray
    overall_ratio: np.ndarray
    speed_at_10000_rpm: np.ndarray
    speed_at_rev_limit: np.ndarray
    top_speed: np.ndarray
    rev_limited: np.ndarray
    shift_speed: np.ndarray
    engine_speed_after_shift: np.ndarray
    engine_speed_drop: np.ndarray


def gearing_table(setup: Setup, options: AccelerationOptions | None = None) -> GearingTable:
    """Speeds per gear, top speed per gear and engine-speed drops at the shifts.

    Parameters
    ----------
    setup : Setup
        The consistent machine's rolling radius, engine and transmission.
    options : AccelerationOptions, optional
        Rev limiter, driveline losses, limits and shift speed as in a corrected run.

    Returns
    -------
    GearingTable
        Top speeds from :func:`~motodyn_core.acceleration_corrected.gear_top_speeds`; shift
        points the options' shift speed or, by default, the crossing of adjacent gears' thrust
        curves (:func:`~motodyn_core.driveline.best_shift_speeds`).
    """
    opts = options or AccelerationOptions()
    tr = setup.transmission
    r = _ratios(setup)
    n = r.size
    top, rev_limited = gear_top_speeds(setup, opts)
    v_shift = (np.append(best_shift_speeds(setup.engine, r[None, :], setup.engine.rev_limit,
                                           opts.shift_speed)[0], top[-1]) if n > 1 else top.copy())
    w_at_shift = v_shift * r
    w_after = np.append(v_shift[:-1] * r[1:], w_at_shift[-1])
    return GearingTable(gear=np.arange(1, n + 1), gear_ratio=np.asarray(tr.gear_ratios),
                        overall_ratio=np.asarray([tr.overall_ratio(g) for g in range(1, n + 1)]),
                        speed_at_10000_rpm=(10000 * RPM) / r,
                        speed_at_rev_limit=setup.engine.rev_limit / r,
                        top_speed=top, rev_limited=rev_limited, shift_speed=v_shift,
                        engine_speed_after_shift=w_after,
                        engine_speed_drop=w_at_shift - w_after)


@array_equality
@dataclass(frozen=True)
class ThrustCurves:
    """Thrust available per gear against road speed, with the limits.

    Attributes
    ----------
    speed : ndarray, shape (n,) [m/s]
    thrust : ndarray, shape (gears, n)
        Engine thrust at the wheel, without traction or wheelie limits. [N]
    in_range : ndarray of bool, shape (gears, n)
        Whether the gear reaches that speed below the rev limit (plot only these).
    resistance : ndarray, shape (n,)
        Drag plus rolling resistance. [N]
    traction_limit : float
        mu * N_r at the thrust that equals it. [N]
    wheelie_limit : float
        Thrust at which the front load reaches zero. [N]
    shift_speed : ndarray, shape (gears-1,)
        Best upshift speeds (thrust-curve crossings, at most the rev limit). [m/s]
    """

    speed: np.ndarray
    thrust: np.ndarray
    in_range: np.ndarray
    resistance: np.ndarray
    traction_limit: float
    wheelie_limit: float
    shift_speed: np.ndarray


def thrust_curves(setup: Setup, speed, options: AccelerationOptions | None = None) -> ThrustCurves:
    """Thrust per gear against speed, resistance and the traction and wheelie limits.

    Parameters
    ----------
    setup : Setup
    speed : array_like, shape (n,)
        Road speeds, positive. [m/s]
    options : AccelerationOptions, optional
        Driveline losses and friction coefficient are taken from here.
    """
    opts = options or AccelerationOptions()
    v = np.asarray(speed, dtype=float)
    if v.ndim != 1 or v.size == 0 or np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise ValidationError("speeds must be a non-empty list of positive finite numbers", field="speed")
    r = _ratios(setup)
    eta = setup.transmission.efficiency if opts.driveline_losses else 1.0
    thrust, _, _ = wheel_thrust(setup.engine, v[None, :], r[:, None], efficiency=eta)
    resistance = road_load(setup.vehicle, body_of(setup, "corrected").mass, v)
    traction = traction_threshold(setup, opts.friction_coefficient, consistent_loads=opts.consistent_loads)
    shift = (best_shift_speeds(setup.engine, r[None, :], setup.engine.rev_limit, opts.shift_speed)[0]
             if r.size > 1 else np.zeros(0))
    return ThrustCurves(speed=v, thrust=thrust, in_range=v[None, :] * r[:, None] <= setup.engine.rev_limit,
                        resistance=resistance, traction_limit=float(traction),
                        wheelie_limit=wheelie_threshold(setup, consistent_loads=opts.consistent_loads),
                        shift_speed=shift)


@array_equality
@dataclass(frozen=True)
class SprocketChange:
    """Effect of a sprocket change, broadcast over the tooth changes.

    Attributes
    ----------
    front, rear : ndarray of int
        New tooth counts.
    ratio_change : ndarray
        Relative change of the overall (and final) ratio, e.g. 0.067 for +6.7 %. [-]
    speed_change : ndarray
        Relative change of road speed at a given engine speed (and of the
        rev-limited top speed in each gear). [-]
    """

    front: np.ndarray
    rear: np.ndarray
    ratio_change: np.ndarray
    speed_change: np.ndarray


def sprocket_change(setup: Setup, front_delta=0, rear_delta=0) -> SprocketChange:
    """Relative change of ratio and speed when the sprockets gain or lose teeth.

    Parameters
    ----------
    setup : Setup
        Its transmission's sprockets are the starting point.
    front_delta, rear_delta : array_like of int
        Teeth added (negative: removed) at the front and rear sprockets. [teeth]

    Examples
    --------
    -1 at the front of a 15/39 drive raises the ratio by 15/14 - 1 = 7.1 %.
    """
    tr = setup.transmission
    fd, rd = np.broadcast_arrays(np.asarray(front_delta), np.asarray(rear_delta))
    front, rear = tr.front_sprocket + fd, tr.rear_sprocket + rd
    if np.any(front < 1) or np.any(rear < 1) or np.any(np.round(fd) != fd) or np.any(np.round(rd) != rd):
        raise ValidationError("sprocket changes must be whole numbers that leave at least one tooth",
                              field="sprocket")
    new = rear / front
    old = tr.final_ratio
    return SprocketChange(front=front, rear=rear, ratio_change=new / old - 1.0,
                          speed_change=old / new - 1.0)


def sprocket_grid(setup: Setup, fronts, rears, options: AccelerationOptions | None = None) -> dict:
    """Score every front x rear sprocket pair by a full corrected run.

    Parameters
    ----------
    setup : Setup
        Everything but the sprockets.
    fronts, rears : array_like of int, shape (nf,) and (nr,)
        Front and rear tooth counts, at most 2500 pairs. [teeth]
    options : AccelerationOptions, optional
        The corrected model's options for every run.

    Returns
    -------
    dict of ndarray, shape (nf, nr)
        As :func:`~motodyn_core.rectilinear.simulate_corrected_batch`, plus
        ``front`` and ``rear`` tooth grids.
    """
    f = np.asarray(fronts)
    r = np.asarray(rears)
    if f.ndim != 1 or r.ndim != 1 or f.size == 0 or r.size == 0 or f.size * r.size > 2500:
        raise ValidationError("sprocket lists must be non-empty with at most 2500 pairs", field="sprocket")
    out = simulate_corrected_batch(setup, f[:, None], r[None, :], options)
    out["front"], out["rear"] = np.broadcast_arrays(f[:, None], r[None, :])
    return out

