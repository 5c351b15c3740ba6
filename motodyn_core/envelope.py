"""Performance envelope: how hard the machine can turn, drive and brake at a speed.

One consistent machine (:func:`motodyn_core.machine.mass_properties`): mass m, centre of
gravity b ahead of the rear contact and h above the ground, wheelbase p, rear wheel radius r.
The machine is a point mass on the road plane with the loads of Table 4 (b from the rear
contact, drag at the centre's height, rolling resistance f_w N at each contact), made
consistent with the motion equation as in the corrected launch model (MODEL.md 3):

    N_f = m g (b + f h)/p - X h/p,   N_r = m g - N_f,

with X the tyres' longitudinal force (drive S > 0, braking -B). In a steady turn of lateral
acceleration a_y the yaw balance about the rear contact splits the lateral force as
F_yf = m a_y b/p, F_yr = m a_y (p - b)/p. Each tyre has a **friction circle**
X_i^2 + F_yi^2 <= (mu N_i)^2 (per tyre, because drive acts on the rear tyre alone and load
transfer moves grip between the tyres; a machine-level circle would let the rear tyre drive
with the front's grip). The limits, named as :data:`LATERAL_LIMITS`, :data:`DRIVE_LIMITS`
and :data:`BRAKE_LIMITS` name them:

- lateral: the rear circle with the thrust that holds the speed against drag and rolling
  resistance, the front circle, and the lean limit: the motorcycle's roll from the real-roll
  formula of thesis 2.3.1 (:func:`~motodyn_core.turning.roll_angle`) at most ``lean_limit``;
- drive: engine power through the best gear (rev limit respected, driveline efficiency,
  clutch slip below the launch speed in first gear as the corrected launch model), the rear
  circle (traction) and the front circle with the front load that is left (at a_y = 0 the
  wheelie threshold of :func:`~motodyn_core.rectilinear.wheelie_threshold`);
- braking, ideal balance: the largest total B that both circles carry together (grip) or
  the rear load reaching what its lateral force needs (at a_y = 0 the stoppie,
  a = g (p - b)/h); front brake only: the front circle.

The equations and their limits are in docs/model/laptime.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._results import array_equality
from .errors import ValidationError
from .machine import mass_properties
from .rectilinear import engine_power
from .setup import RPM, Setup

__all__ = ["EnvelopeOptions", "Bound", "GGEnvelope", "LATERAL_LIMITS", "DRIVE_LIMITS",
           "BRAKE_LIMITS", "max_lateral", "max_drive", "max_brake", "gg_envelope",
           "lean_limit_ideal_roll", "best_gear"]

#: What limits the lateral acceleration.
LATERAL_LIMITS = ("grip", "lean")
#: What limits the forward acceleration.
DRIVE_LIMITS = ("power", "traction", "wheelie", "rev_limit")
#: What limits the deceleration: both tyres' grip (ideal balance), the front tyre's grip
#: (front brake only), the rear wheel lifting.
BRAKE_LIMITS = ("braking_grip", "front_grip", "stoppie")

#: Bisection steps for the braking force with both brakes (2^-44 of the bracket).
_BISECT = 44


def _check_range(name: str, value, unit: str, lo: float, hi: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or not lo <= value <= hi:
        raise ValidationError(f"{name} = {value!r} {unit} is out of range: allowed {lo:g} to {hi:g} "
                              f"{unit}".replace("  ", " "), field=name, value=value, unit=unit,
                              allowed=f"{lo:g} to {hi:g} {unit}".strip())


def _check_bool(name: str, value) -> None:
    if not isinstance(value, (bool, np.bool_)):
        raise ValidationError(f"{name} must be true or false, got {value!r}", field=name, value=value,
                              allowed="true or false")


@dataclass(frozen=True, kw_only=True)
class EnvelopeOptions:
    """Parameters of the performance envelope (docs/model/laptime.md).

    Attributes
    ----------
    friction_coefficient : float
        Tyre-road friction coefficient mu, both tyres, 0.1 to 2.5; default 1.2 as the
        corrected launch model. [-]
    lean_limit : float
        Largest roll angle of the motorcycle (its plane, not the ideal roll), 5 to 70 deg;
        default 56 deg, a sports machine on race tyres (ground clearance and the tyre's
        edge). [rad]
    aerodynamic_drag : bool
        Drag 1/2 rho C_D A V^2 acts (off: for closed-form checks).
    rolling_resistance : bool
        Rolling resistance f_w N acts at both contacts (off: f_w = 0 in forces and loads).
    driveline_losses : bool
        Engine power times the transmission's efficiency.
    shift_speed : float or None
        None: at each speed the gear that gives the most thrust (the crossing of the thrust
        curves, below the rev limit). A number: upshift at this engine speed, i.e. the lowest
        gear whose engine speed does not exceed it. [rad/s]
    launch_speed : float
        Engine speed held by the slipping clutch in first gear below the speed at which
        first gear reaches it; default 8000 rpm as the corrected launch model. [rad/s]
    """

    friction_coefficient: float = 1.2
    lean_limit: float = math.radians(56.0)
    aerodynamic_drag: bool = True
    rolling_resistance: bool = True
    driveline_losses: bool = True
    shift_speed: float | None = None
    launch_speed: float = 8000 * RPM

    def __post_init__(self) -> None:
        _check_range("friction_coefficient", self.friction_coefficient, "", 0.1, 2.5)
        _check_range("lean_limit", self.lean_limit, "rad", math.radians(5.0), math.radians(70.0))
        for name in ("aerodynamic_drag", "rolling_resistance", "driveline_losses"):
            _check_bool(name, getattr(self, name))
        if self.shift_speed is not None:
            _check_range("shift_speed", self.shift_speed, "rad/s", 50.0, 3000.0)
        _check_range("launch_speed", self.launch_speed, "rad/s", 50.0, 3000.0)


@array_equality
@dataclass(frozen=True)
class Bound:
    """A limit value and what sets it; arrays of the input's broadcast shape.

    Attributes
    ----------
    value : float or ndarray
        The limit: a lateral acceleration, a forward acceleration (may be negative at the
        top speed) or a deceleration (positive). [m/s^2]
    limit : str or ndarray of str
        What binds, from :data:`LATERAL_LIMITS`, :data:`DRIVE_LIMITS` or :data:`BRAKE_LIMITS`.
    """

    value: float | np.ndarray
    limit: str | np.ndarray


@array_equality
@dataclass(frozen=True)
class GGEnvelope:
    """Boundary of the g-g diagram at each speed.

    Attributes
    ----------
    speed : float or ndarray, shape (m,)
        [m/s]
    long_accel, lat_accel : ndarray, shape (n,) or (m, n)
        The boundary as a closed curve: first the drive side from full lateral acceleration
        to the left (a_y < 0) to full to the right, then the braking side back. Forward
        acceleration is positive, braking negative; net of drag and rolling resistance. [m/s^2]
    max_lateral : float or ndarray, shape (m,)
        [m/s^2]
    max_drive : float or ndarray, shape (m,)
        Forward acceleration at a_y = 0. [m/s^2]
    max_brake : float or ndarray, shape (m,)
        Deceleration at a_y = 0, positive. [m/s^2]
    """

    speed: float | np.ndarray
    long_accel: np.ndarray
    lat_accel: np.ndarray
    max_lateral: float | np.ndarray
    max_drive: float | np.ndarray
    max_brake: float | np.ndarray


@dataclass(frozen=True)
class _Machine:
    """Constants of one machine under one set of options (SI)."""

    m: float
    g: float
    p: float
    b: float
    h: float
    mu: float
    kd: float                # drag force per V^2 [N s^2/m^2]
    rolling: float           # rolling resistance f m g [N]
    c_front: float           # static front load with rolling, m g (b + f h)/p [N]
    c_rear: float            # m g - c_front [N]
    section_radius: float    # rear tyre t [m]
    ay_lean: float           # lateral acceleration at the lean limit [m/s^2]
    eta: float
    gear_ratios: np.ndarray  # gearbox ratio of each gear [-]
    wheel_ratio: float       # primary ratio / rear wheel radius [1/m]
    final_ratio: float
    rev_limit: float
    launch_speed: float
    shift_speed: float | None
    engine: object


def lean_limit_ideal_roll(lean_limit, *, cg_height, section_radius):
    """Ideal roll at which the real roll of thesis 2.3.1 reaches ``lean_limit``.

    Inverts phi = phi_i + asin(t sin(phi_i)/(h - t)): with k = t/(h - t),
    sin(phi - phi_i) = k sin(phi_i), so tan(phi_i) = sin(phi)/(cos(phi) + k).

    Parameters
    ----------
    lean_limit : array_like
        Roll angle of the motorcycle phi, in [0, pi/2). [rad]
    cg_height : float
        Height h of the centre of gravity. [m]
    section_radius : float
        Tyre cross-section radius t, below h. [m]

    Returns
    -------
    float or ndarray
        Ideal roll phi_i; the lateral acceleration it allows is g tan(phi_i). [rad]
    """
    phi = np.asarray(lean_limit, dtype=float)
    if cg_height <= section_radius:
        raise ValidationError("centre of gravity height must be above the tyre's cross-section radius",
                              field="cg_height", value=cg_height, unit="m")
    k = section_radius / (cg_height - section_radius)
    out = np.arctan2(np.sin(phi), np.cos(phi) + k)
    return float(out) if out.ndim == 0 else out


def _machine(setup: Setup, options: EnvelopeOptions | None, final_ratio: float | None = None) -> _Machine:
    opts = options or EnvelopeOptions()
    if not isinstance(opts, EnvelopeOptions):
        raise ValidationError("options must be EnvelopeOptions (or LapOptions)", field="options")
    mp = mass_properties(setup)
    v, tr, eng = setup.vehicle, setup.transmission, setup.engine
    m, g, p, b, h = mp.mass, v.gravity, v.wheelbase, mp.cg_from_rear, mp.cg_height
    f = v.rolling_coefficient if opts.rolling_resistance else 0.0
    c_front = m * g * (b + f * h) / p
    t = setup.section_radius
    if opts.shift_speed is not None and opts.shift_speed > eng.rev_limit:
        raise ValidationError(f"shift engine speed {opts.shift_speed / RPM:.0f} rpm is above the rev limit "
                              f"{eng.rev_limit / RPM:.0f} rpm", field="shift_speed", value=opts.shift_speed,
                              unit="rad/s", allowed=f"up to {eng.rev_limit:g} rad/s")
    if opts.launch_speed >= eng.rev_limit:
        raise ValidationError(f"launch engine speed {opts.launch_speed / RPM:.0f} rpm is not below the rev "
                              f"limit {eng.rev_limit / RPM:.0f} rpm", field="launch_speed",
                              value=opts.launch_speed, unit="rad/s", allowed=f"below {eng.rev_limit:g} rad/s")
    phi_i = lean_limit_ideal_roll(opts.lean_limit, cg_height=h, section_radius=t)
    return _Machine(
        m=m, g=g, p=p, b=b, h=h, mu=opts.friction_coefficient,
        kd=0.5 * v.air_density * v.drag_area if opts.aerodynamic_drag else 0.0,
        rolling=f * m * g, c_front=c_front, c_rear=m * g - c_front, section_radius=t,
        ay_lean=g * math.tan(phi_i), eta=tr.efficiency if opts.driveline_losses else 1.0,
        gear_ratios=np.asarray(tr.gear_ratios), wheel_ratio=tr.primary_ratio / mp.rear_wheel_radius,
        final_ratio=tr.final_ratio if final_ratio is None else float(final_ratio),
        rev_limit=eng.rev_limit, launch_speed=opts.launch_speed, shift_speed=opts.shift_speed,
        engine=eng)


# ---------------------------------------------------------------- tyre limits (a_y >= 0)

def _resistance(mc: _Machine, speed):
    return mc.kd * speed * speed + mc.rolling


def _traction_coefficients(mc: _Machine, c_load: float):
    """S_max = alpha + sqrt(beta - gamma a_y^2) for a tyre whose load grows by X h/p.

    From X^2 + F_y^2 <= mu^2 (c_load + X h/p)^2 with F_y = m a_y (share): with c = mu h/p,
    (1 - c^2) X^2 - 2 mu c c_load X - (mu^2 c_load^2 - F_y^2) <= 0. For c >= 1 the tyre
    never slides before the other wheel lifts: alpha = inf.
    """
    c = mc.mu * mc.h / mc.p
    if c >= 1.0:
        return math.inf, 0.0, 0.0
    d = 1.0 - c * c
    return mc.mu * c_load * c / d, (mc.mu * c_load / d) ** 2, 1.0 / d


def _rear_traction(mc: _Machine, ay):
    """Largest rear drive force the rear circle carries at lateral acceleration a_y. [N]"""
    alpha, beta, gamma = _traction_coefficients(mc, mc.c_rear)
    lat = mc.m * ay * (mc.p - mc.b) / mc.p
    q = beta - gamma * lat * lat
    return alpha + np.sqrt(np.maximum(q, 0.0))


def _front_drive(mc: _Machine, ay):
    """Drive force at which the front load falls to what its lateral force needs. [N]"""
    lat_f = mc.m * ay * mc.b / mc.p
    return (mc.c_front - lat_f / mc.mu) * mc.p / mc.h


def _stoppie_force(mc: _Machine, ay):
    """Braking force at which the rear load falls to what its lateral force needs. [N]"""
    lat_r = mc.m * ay * (mc.p - mc.b) / mc.p
    return np.maximum((mc.c_rear - lat_r / mc.mu) * mc.p / mc.h, 0.0)


def _front_brake(mc: _Machine, ay):
    """Largest front braking force the front circle carries (load grows by B h/p). [N]"""
    alpha, beta, gamma = _traction_coefficients(mc, mc.c_front)
    lat = mc.m * ay * mc.b / mc.p
    return alpha + np.sqrt(np.maximum(beta - gamma * lat * lat, 0.0))


def _least_rear_drive(mc: _Machine, lat_r):
    """Smallest rear drive force with which the rear circle carries ``lat_r``. [N]

    Positive where F_yr > mu N_r at zero longitudinal force: the drive force's load transfer
    S h/p must help (near the lateral limit the machine cannot brake, only hold or slow by
    drag). The lower root of (1 - c^2) S^2 - 2 mu c c_r S - (mu^2 c_r^2 - F_yr^2) = 0.
    """
    c = mc.mu * mc.h / mc.p
    mu_c = mc.mu * mc.c_rear
    if c == 1.0:
        s = (lat_r ** 2 - mu_c ** 2) / (2.0 * mu_c)
    else:
        s = (mu_c * c - np.sqrt(np.maximum(mu_c ** 2 - (1.0 - c * c) * lat_r ** 2, 0.0))) / (1.0 - c * c)
    return np.maximum(s, 0.0)


def _brake_spare(mc: _Machine, ay, bf):
    """Grip both circles have left at total braking force ``bf``, minus ``bf``. [N]"""
    lat_f = mc.m * ay * mc.b / mc.p
    lat_r = mc.m * ay * (mc.p - mc.b) / mc.p
    k = mc.h / mc.p
    nf = mc.c_front + bf * k
    nr = mc.c_rear - bf * k
    cap = np.sqrt(np.maximum((mc.mu * nf) ** 2 - lat_f ** 2, 0.0)) \
        + np.sqrt(np.maximum((mc.mu * nr) ** 2 - lat_r ** 2, 0.0))
    return cap - bf


def _stoppie_binds(mc: _Machine, ay):
    """Whether the rear load, not the grip, limits braking with both brakes at |a_y|."""
    hi = _stoppie_force(mc, ay)
    return (_brake_spare(mc, ay, hi) >= 0.0) & (hi > 0.0)


def _both_brakes(mc: _Machine, ay):
    """Largest total braking force with an ideal balance, and whether the stoppie binds.

    Both circles: B <= sqrt((mu N_f)^2 - F_yf^2) + sqrt((mu N_r)^2 - F_yr^2) with
    N_f = c_f + B h/p, N_r = c_r - B h/p. The right side minus B is concave in B, so the
    feasible B form an interval from 0: bisection on feasibility, up to the stoppie force.
    Where the rear circle cannot carry F_yr without drive (F_yr > mu c_r), B is minus the
    least drive force (:func:`_least_rear_drive`). Returns (B [N], stoppie bool).
    """
    ay = np.asarray(ay, dtype=float)
    hi = _stoppie_force(mc, ay)
    stoppie = _stoppie_binds(mc, ay)
    lo = np.zeros_like(hi)
    top = hi.copy()
    for _ in range(_BISECT):
        mid = 0.5 * (lo + top)
        ok = _brake_spare(mc, ay, mid) >= 0.0
        lo = np.where(ok, mid, lo)
        top = np.where(ok, top, mid)
    force = np.where(stoppie, hi, lo)
    lat_r = mc.m * ay * (mc.p - mc.b) / mc.p
    force = np.where(lat_r > mc.mu * mc.c_rear, -_least_rear_drive(mc, lat_r), force)
    return force, stoppie


# ---------------------------------------------------------------- engine

def _gear_ratios_over_v(mc: _Machine, final_ratio=None):
    """Engine speed per road speed in each gear, shape final_ratio's + (gears,). [1/m]"""
    final = mc.final_ratio if final_ratio is None else np.asarray(final_ratio, dtype=float)
    return mc.gear_ratios * mc.wheel_ratio * np.expand_dims(final, -1)


def _engine_thrust(mc: _Machine, speed, ratios=None):
    """Thrust at the rear contact in the chosen gear, and that gear (0-based).

    ``ratios``: engine speed per road speed of each gear, shape (..., gears) broadcasting
    with speed[..., None]. Below the speed at which first gear reaches the launch speed the
    clutch slips in first (thrust from the torque at the launch speed); above it the best
    gear (or the shift-speed rule) among those below the rev limit; above top gear's rev
    limit speed, top gear at the rev limit.
    """
    v = np.asarray(speed, dtype=float)
    r = _gear_ratios_over_v(mc) if ratios is None else ratios
    n = r.shape[-1]
    v_top = mc.rev_limit / r[..., -1]
    vc = np.minimum(v, v_top)[..., None]
    w = vc * r
    p = engine_power(mc.engine, w) * mc.eta
    with np.errstate(divide="ignore", invalid="ignore"):
        thrust = p / np.maximum(vc, 1e-300)
    usable = w <= mc.rev_limit * (1.0 + 1e-12)
    if mc.shift_speed is None:
        gear = np.argmax(np.where(usable, thrust, -np.inf), axis=-1)
    else:
        below = w <= mc.shift_speed * (1.0 + 1e-12)
        gear = np.where(below.any(axis=-1), np.argmax(below, axis=-1), n - 1)
    s = np.take_along_axis(thrust, gear[..., None], axis=-1)[..., 0]
    slipping = vc[..., 0] * r[..., 0] < mc.launch_speed
    s_launch = engine_power(mc.engine, mc.launch_speed) * mc.eta / mc.launch_speed * r[..., 0]
    s = np.where(slipping, s_launch, s)
    gear = np.where(slipping, 0, gear)
    return s, gear


def best_gear(setup: Setup, speed, options: EnvelopeOptions | None = None):
    """Gear and engine speed the envelope uses at each road speed.

    Parameters
    ----------
    setup : Setup
    speed : array_like
        Road speed, not negative. [m/s]
    options : EnvelopeOptions, optional
        ``shift_speed`` selects the rule (best thrust or upshift speed).

    Returns
    -------
    gear : int or ndarray of int
        1-based.
    engine_speed : float or ndarray
        In that gear; the launch speed while the clutch slips in first. [rad/s]
    """
    mc = _machine(setup, options)
    v = _speed_array(speed)
    _, gear = _engine_thrust(mc, v)
    r = _gear_ratios_over_v(mc)
    w = np.minimum(v, mc.rev_limit / r[-1]) * r[gear]
    w = np.where(gear == 0, np.maximum(w, mc.launch_speed), w)
    return _out(gear + 1), _out(w)


# ---------------------------------------------------------------- public limits

def _speed_array(speed) -> np.ndarray:
    v = np.asarray(speed, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v < 0) or np.any(v > 200.0):
        raise ValidationError("speed must be finite, 0 to 200 m/s", field="speed", unit="m/s",
                              allowed="0 to 200 m/s")
    return v


def _lateral_array(lateral) -> np.ndarray:
    a = np.asarray(lateral, dtype=float)
    if np.any(~np.isfinite(a)) or np.any(np.abs(a) > 100.0):
        raise ValidationError("lateral acceleration must be finite, within 100 m/s^2", field="lateral",
                              unit="m/s^2", allowed="-100 to 100 m/s^2")
    return np.abs(a)


def _out(x):
    x = np.asarray(x)
    return x.item() if x.ndim == 0 else x


def _max_lateral(mc: _Machine, v):
    """(a_y max, lean binds) at speed v: both circles holding the speed, and the lean limit."""
    s = _resistance(mc, v)
    nr = mc.c_rear + s * mc.h / mc.p
    nf = mc.c_front - s * mc.h / mc.p
    ay_rear = np.sqrt(np.maximum((mc.mu * nr) ** 2 - s * s, 0.0)) * mc.p / (mc.m * (mc.p - mc.b))
    ay_front = np.maximum(mc.mu * nf, 0.0) * mc.p / (mc.m * mc.b)
    grip = np.minimum(ay_rear, ay_front)
    lean = mc.ay_lean <= grip
    return np.where(lean, mc.ay_lean, grip), lean


def max_lateral(setup: Setup, speed, options: EnvelopeOptions | None = None) -> Bound:
    """Largest steady lateral acceleration at a speed.

    a_y <= min(rear circle, front circle, g tan(phi_i,max)): the rear tyre carries
    F_yr = m a_y (p - b)/p beside the thrust S = 1/2 rho C_D A V^2 + f m g that holds the
    speed (whether or not the engine can give it), the front F_yf = m a_y b/p with its load
    reduced by S h/p; phi_i,max from :func:`lean_limit_ideal_roll` (thesis 2.3.1).

    Parameters
    ----------
    setup : Setup
    speed : array_like
        Forward speed. [m/s]
    options : EnvelopeOptions, optional

    Returns
    -------
    Bound
        ``value`` the lateral acceleration [m/s^2], ``limit`` "grip" or "lean".
    """
    mc = _machine(setup, options)
    ay, lean = _max_lateral(mc, _speed_array(speed))
    return Bound(_out(ay), _out(np.asarray(LATERAL_LIMITS)[lean.astype(int)]))


def _max_drive(mc: _Machine, v, ay, ratios=None):
    """(forward acceleration, DRIVE_LIMITS index) at speed v and |a_y|."""
    s_eng, _ = _engine_thrust(mc, v, ratios)
    s_tr = _rear_traction(mc, ay)
    s_wh = _front_drive(mc, ay)
    s = np.minimum(np.minimum(s_eng, s_tr), s_wh)
    code = np.where(s_tr < s_eng, 1, 0)
    code = np.where(s_wh < np.minimum(s_eng, s_tr), 2, code)
    r = _gear_ratios_over_v(mc) if ratios is None else ratios
    at_rev = v >= mc.rev_limit / r[..., -1] * (1.0 - 1e-9)
    res = _resistance(mc, v)
    s = np.where(at_rev, np.minimum(s, res), s)
    code = np.where(at_rev & (s >= res * (1 - 1e-12)), 3, code)
    return (s - res) / mc.m, code


def max_drive(setup: Setup, speed, lateral=0.0, options: EnvelopeOptions | None = None) -> Bound:
    """Largest forward acceleration at a speed and lateral acceleration, net of resistance.

    a = (min(S_engine, S_traction(a_y), S_front(a_y)) - 1/2 rho C_D A V^2 - f m g)/m with
    S_engine = eta P(omega)/V in the best gear below the rev limit (clutch slip in first
    below the launch speed), S_traction from the rear circle with the load transfer
    S h/p (at a_y = 0 the traction threshold of the corrected launch model), S_front where
    the front load falls to F_yf/mu (at a_y = 0 the wheelie threshold). At top gear's
    rev-limit speed the limiter holds the speed: the acceleration is at most 0.

    Parameters
    ----------
    setup : Setup
    speed : array_like
        Forward speed. [m/s]
    lateral : array_like
        Lateral acceleration; its sign does not matter. [m/s^2]
    options : EnvelopeOptions, optional

    Returns
    -------
    Bound
        ``value`` [m/s^2] (negative where resistance exceeds the thrust), ``limit`` from
        :data:`DRIVE_LIMITS`.
    """
    mc = _machine(setup, options)
    v, ay = np.broadcast_arrays(_speed_array(speed), _lateral_array(lateral))
    a, code = _max_drive(mc, v, ay)
    return Bound(_out(a), _out(np.asarray(DRIVE_LIMITS)[code]))


def _max_brake(mc: _Machine, v, ay, front_only=False):
    """(deceleration, BRAKE_LIMITS index, tyre braking force B [N], negative: drive needed)."""
    stop = _stoppie_force(mc, ay)
    if front_only:
        grip = _front_brake(mc, ay)
        stoppie = stop <= grip
        force = np.minimum(grip, stop)
        lat_r = mc.m * ay * (mc.p - mc.b) / mc.p
        force = np.where(lat_r > mc.mu * mc.c_rear, -_least_rear_drive(mc, lat_r), force)
        code = np.where(stoppie, 2, 1)
    else:
        force, stoppie = _both_brakes(mc, ay)
        code = np.where(stoppie, 2, 0)
    return (force + _resistance(mc, v)) / mc.m, code, force


def max_brake(setup: Setup, speed, lateral=0.0, options: EnvelopeOptions | None = None, *,
              front_only: bool = False) -> Bound:
    """Largest deceleration at a speed and lateral acceleration, drag and rolling helping.

    a = (B + 1/2 rho C_D A V^2 + f m g)/m. Both brakes (ideal balance): the largest B both
    friction circles carry, at most the force at which the rear load falls to F_yr/mu
    (at a_y = 0: B = mu m g, or the stoppie a = g (p - b)/h). Front brake only: B from the
    front circle with N_f = m g (b + f h)/p + B h/p, i.e. B = mu N_f solved at a_y = 0.
    Near the lateral limit the rear tyre needs some drive force (its load transfer) to carry
    its lateral force: B < 0 there, and at the limit the deceleration falls to 0.

    Parameters
    ----------
    setup : Setup
    speed : array_like
        Forward speed. [m/s]
    lateral : array_like
        Lateral acceleration; its sign does not matter. [m/s^2]
    options : EnvelopeOptions, optional
    front_only : bool
        Front brake alone.

    Returns
    -------
    Bound
        ``value`` the deceleration [m/s^2], positive except at the lateral limit (0 there);
        ``limit`` from :data:`BRAKE_LIMITS`.
    """
    mc = _machine(setup, options)
    _check_bool("front_only", front_only)
    v, ay = np.broadcast_arrays(_speed_array(speed), _lateral_array(lateral))
    d, code, _ = _max_brake(mc, v, ay, front_only)
    return Bound(_out(d), _out(np.asarray(BRAKE_LIMITS)[code]))


def gg_envelope(setup: Setup, speed, n: int = 181, options: EnvelopeOptions | None = None) -> GGEnvelope:
    """The g-g diagram's boundary at one or more speeds.

    For each speed, lateral accelerations a_y = a_y,max sin(theta) (denser near the
    lateral limit, where the boundary turns fastest), the drive side from
    :func:`max_drive` and the braking side from :func:`max_brake` (both brakes).

    Parameters
    ----------
    setup : Setup
    speed : float or array_like, shape (m,)
        Forward speeds. [m/s]
    n : int
        Points of the closed boundary, 8 to 4001. [-]
    options : EnvelopeOptions, optional

    Returns
    -------
    GGEnvelope
        Boundary arrays of shape (n,) for a scalar speed, (m, n) for m speeds.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 8 <= n <= 4001:
        raise ValidationError(f"n = {n!r} is out of range: allowed whole numbers 8 to 4001", field="n",
                              value=n, allowed="8 to 4001")
    mc = _machine(setup, options)
    v = _speed_array(speed)
    if v.ndim > 1:
        raise ValidationError("speed must be a number or a 1-D list", field="speed")
    ay_max, _ = _max_lateral(mc, v)
    n_drive = n // 2
    th_d = np.linspace(-0.5 * np.pi, 0.5 * np.pi, n_drive)
    th_b = np.linspace(0.5 * np.pi, -0.5 * np.pi, n - n_drive)
    vv = v[..., None]
    lat_d = ay_max[..., None] * np.sin(th_d)
    lat_b = ay_max[..., None] * np.sin(th_b)
    drive, _ = _max_drive(mc, np.broadcast_to(vv, lat_d.shape), np.abs(lat_d))
    brake, _, _ = _max_brake(mc, np.broadcast_to(vv, lat_b.shape), np.abs(lat_b))
    a0, _ = _max_drive(mc, v, np.zeros_like(v))
    b0, _, _ = _max_brake(mc, v, np.zeros_like(v))
    return GGEnvelope(speed=_out(v), long_accel=np.concatenate([drive, -brake], axis=-1),
                      lat_accel=np.concatenate([lat_d, lat_b], axis=-1), max_lateral=_out(ay_max),
                      max_drive=_out(a0), max_brake=_out(b0))
