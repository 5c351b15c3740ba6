"""Straight-line braking from a speed to rest or to a lower speed (docs/model/laptime.md).

The consistent machine of :func:`motodyn_core.machine.mass_properties` (mass m, centre b ahead
of the rear contact and h high, wheelbase p) with the loads of Table 4 made consistent with the
motion equation (b from the rear contact, drag at the centre's height):

    N_f = m g (b + f h)/p + B h/p,   N_r = m g - N_f,

B the tyres' total braking force. The deceleration is a = (B + 1/2 rho C_D A V^2 + f m g)/m.

- Both brakes, ideal balance (each tyre braked in proportion to its load):
  B = min(mu m g, m g (p - b - f h)/h), the second the stoppie (N_r = 0); with the rolling
  resistance it gives a = g (p - b)/h, and with drag and rolling resistance off
  a = min(mu g, g (p - b)/h).
- Front brake only: B = mu N_f with N_f from the load transfer, solved:
  B = mu m g (b + f h)/p / (1 - mu h/p) (infinite for mu h/p >= 1), at most the stoppie.
- Engine braking (optional, off by default): a constant drag torque of the closed-throttle
  engine, ``engine_braking_torque`` at the crankshaft, through the gear the envelope would
  use at that speed (the rider shifts down as the speed falls; none below the speed at which
  first gear reaches the launch engine speed, where the clutch is pulled). It acts at the
  rear tyre, within the rear tyre's grip. With an ideal balance the brakes already use all
  the grip, so engine braking only changes front-brake-only stops.

The deceleration depends on speed alone, so time and distance are the quadratures
t = int dV / a(V), x = int V dV / a(V) over a fine speed grid, resampled on a uniform time grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._results import array_equality
from .envelope import (EnvelopeOptions, _check_bool, _check_range, _engine_thrust, _gear_ratios_over_v,
                       _machine, _resistance)
from .errors import ValidationError
from .setup import Setup

__all__ = ["BrakeOptions", "BrakeRun", "LIMITS", "brake", "brake_deceleration"]

#: What limits the braking: "grip" (both tyres, ideal balance), "front_grip" (front brake
#: only) or "stoppie" (rear load at zero).
LIMITS = ("grip", "front_grip", "stoppie")

#: Points of the speed grid of the quadrature.
_N_SPEED = 4001


@dataclass(frozen=True, kw_only=True)
class BrakeOptions:
    """Parameters of a braking run.

    Attributes
    ----------
    friction_coefficient : float
        Tyre-road friction coefficient mu, 0.1 to 2.5; default 1.2 as the corrected launch
        model. [-]
    aerodynamic_drag : bool
        Drag 1/2 rho C_D A V^2 helps (off for closed-form checks).
    rolling_resistance : bool
        Rolling resistance f_w N helps (off: f_w = 0 in forces and loads).
    engine_braking : bool
        Add the engine's closed-throttle drag torque at the rear tyre (off by default).
    engine_braking_torque : float
        That torque at the crankshaft, 0 to 200 N m; default 25 N m, a motodyn assumption
        for a twin of about 850 cm^3 (the thesis gives none). [N m]
    time_step : float
        Interval of the output time grid, 0.001 to 0.5 s. [s]
    """

    friction_coefficient: float = 1.2
    aerodynamic_drag: bool = True
    rolling_resistance: bool = True
    engine_braking: bool = False
    engine_braking_torque: float = 25.0
    time_step: float = 0.01

    def __post_init__(self) -> None:
        _check_range("friction_coefficient", self.friction_coefficient, "", 0.1, 2.5)
        for name in ("aerodynamic_drag", "rolling_resistance", "engine_braking"):
            _check_bool(name, getattr(self, name))
        _check_range("engine_braking_torque", self.engine_braking_torque, "N m", 0.0, 200.0)
        _check_range("time_step", self.time_step, "s", 1e-3, 0.5)


@array_equality
@dataclass(frozen=True)
class BrakeRun:
    """A braking run on a uniform time grid; every array has shape (n,).

    Attributes
    ----------
    setup_name : str
    options : BrakeOptions
    front_only : bool
    from_speed, to_speed : float [m/s]
    time : ndarray [s]
    speed : ndarray [m/s]
    deceleration : ndarray
        Positive when slowing. [m/s^2]
    distance : ndarray
        From the start of braking. [m]
    front_load, rear_load : ndarray
        Vertical tyre loads. [N]
    limit : ndarray of str
        From :data:`LIMITS`, at each sample.
    limited_by : str
        The limit at the start of braking.
    total_distance, total_time : float
        To ``to_speed``. [m], [s]
    """

    setup_name: str
    options: BrakeOptions
    front_only: bool
    from_speed: float
    to_speed: float
    time: np.ndarray
    speed: np.ndarray
    deceleration: np.ndarray
    distance: np.ndarray
    front_load: np.ndarray
    rear_load: np.ndarray
    limit: np.ndarray
    limited_by: str
    total_distance: float
    total_time: float


def _braking_forces(mc, speed, front_only: bool, opts: BrakeOptions):
    """Tyre braking force B [N] and its LIMITS index at each speed."""
    v = np.asarray(speed, dtype=float)
    k = mc.h / mc.p
    c = mc.mu * k
    stoppie = mc.c_rear / k
    if opts.engine_braking:
        _, gear = _engine_thrust(mc, v)
        ratios = _gear_ratios_over_v(mc)
        clutch_out = v * ratios[0] < mc.launch_speed
        engine = np.where(clutch_out, 0.0, opts.engine_braking_torque * ratios[gear])
    else:
        engine = np.zeros(v.shape)
    if not front_only:
        grip = mc.mu * (mc.c_front + mc.c_rear)
        force = np.full(v.shape, min(grip, stoppie))
        code = np.full(v.shape, 2 if stoppie <= grip else 0)
        return force, code
    if c >= 1.0:
        return np.full(v.shape, stoppie), np.full(v.shape, 2)
    # Rear force within the rear tyre's grip while the front is at its own: from
    # B_f = mu (c_f + F_r h/p)/(1 - c) and F_r <= mu (c_r - (B_f + F_r) h/p).
    rear = np.minimum(engine, max(mc.mu * ((1.0 - c) * mc.c_rear - c * mc.c_front), 0.0))
    front = mc.mu * (mc.c_front + rear * k) / (1.0 - c)
    total = front + rear
    code = np.where(total >= stoppie, 2, 1)
    return np.minimum(total, stoppie), code


def _options(options) -> BrakeOptions:
    opts = BrakeOptions() if options is None else options
    if not isinstance(opts, BrakeOptions):
        raise ValidationError("options must be BrakeOptions", field="options")
    return opts


def _brake_machine(setup: Setup, opts: BrakeOptions):
    return _machine(setup, EnvelopeOptions(friction_coefficient=opts.friction_coefficient,
                                           aerodynamic_drag=opts.aerodynamic_drag,
                                           rolling_resistance=opts.rolling_resistance))


def brake_deceleration(setup: Setup, speed, *, front_only: bool = False,
                       options: BrakeOptions | None = None):
    """Deceleration of a straight-line stop at each speed, and what limits it.

    Parameters
    ----------
    setup : Setup
    speed : array_like
        Forward speed, 0 to 200 m/s. [m/s]
    front_only : bool
        Front brake alone.
    options : BrakeOptions, optional

    Returns
    -------
    deceleration : float or ndarray
        (B + 1/2 rho C_D A V^2 + f m g)/m, positive. [m/s^2]
    limit : str or ndarray of str
        From :data:`LIMITS`.
    """
    opts = _options(options)
    _check_bool("front_only", front_only)
    v = np.asarray(speed, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v < 0) or np.any(v > 200.0):
        raise ValidationError("speed must be finite, 0 to 200 m/s", field="speed", unit="m/s",
                              allowed="0 to 200 m/s")
    mc = _brake_machine(setup, opts)
    force, code = _braking_forces(mc, v, front_only, opts)
    a = (force + _resistance(mc, v)) / mc.m
    lim = np.asarray(LIMITS)[code]
    return (float(a), str(lim)) if v.ndim == 0 else (a, lim)


def brake(setup: Setup, from_speed: float, to_speed: float = 0.0, front_only: bool = False,
          options: BrakeOptions | None = None) -> BrakeRun:
    """Brake in a straight line from ``from_speed`` to ``to_speed`` as hard as the tyres allow.

    Parameters
    ----------
    setup : Setup
    from_speed : float
        Speed at the start, 0.5 to 150 m/s. [m/s]
    to_speed : float
        Speed at the end, 0 up to below ``from_speed``. [m/s]
    front_only : bool
        Front brake alone (default both, ideal balance).
    options : BrakeOptions, optional

    Returns
    -------
    BrakeRun
        Time series on a uniform grid of at most ``options.time_step``, ending exactly at
        ``to_speed``. Without drag and rolling resistance the totals are the closed forms
        x = (V0^2 - V1^2)/(2 a) and t = (V0 - V1)/a.
    """
    opts = _options(options)
    _check_bool("front_only", front_only)
    _check_range("from_speed", from_speed, "m/s", 0.5, 150.0)
    _check_range("to_speed", to_speed, "m/s", 0.0, 150.0)
    if to_speed >= from_speed:
        raise ValidationError(f"to_speed = {to_speed:g} m/s must be below from_speed = {from_speed:g} m/s",
                              field="to_speed", value=to_speed, unit="m/s",
                              allowed=f"0 to below {from_speed:g} m/s")
    mc = _brake_machine(setup, opts)
    v = np.linspace(float(from_speed), float(to_speed), _N_SPEED)
    force, code = _braking_forces(mc, v, front_only, opts)
    decel = (force + _resistance(mc, v)) / mc.m
    dv = -np.diff(v)
    inv = 1.0 / decel
    t_grid = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * dv)])
    x_grid = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] * inv[1:] + v[:-1] * inv[:-1]) * dv)])
    total_t, total_x = float(t_grid[-1]), float(x_grid[-1])
    n = int(math.ceil(total_t / opts.time_step - 1e-9)) + 1
    t = np.linspace(0.0, total_t, max(n, 2))
    speed = np.interp(t, t_grid, v)
    force_t, code_t = _braking_forces(mc, speed, front_only, opts)
    front = mc.c_front + force_t * mc.h / mc.p
    return BrakeRun(setup_name=setup.name, options=opts, front_only=bool(front_only),
                    from_speed=float(from_speed), to_speed=float(to_speed), time=t, speed=speed,
                    deceleration=(force_t + _resistance(mc, speed)) / mc.m,
                    distance=np.interp(t, t_grid, x_grid), front_load=front,
                    rear_load=mc.m * mc.g - front, limit=np.asarray(LIMITS)[code_t],
                    limited_by=str(LIMITS[int(code[0])]), total_distance=total_x, total_time=total_t)
