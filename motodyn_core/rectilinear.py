"""Rectilinear motion: the thesis's acceleration model and a corrected launch model.

Two variants, never mixed (MODEL.md sections 2 and 3):

``"published"`` -- :func:`simulate_published`, the Simulink model
    rectilinear_motion.mdl as printed: thrust F = P/V from V(0) = 0.01 m/s in one
    gear, rolling resistance f_w m g, drag 1/2 rho C_D A V^2, loads of Table 4.
    Integrated with scipy's adaptive DOP853, because the singular start makes
    fixed-step results depend on the step (MODEL.md 2).

``"corrected"`` -- :func:`simulate_corrected`, the same vehicle with clutch slip
    at launch, traction and wheelie limits, rev limiter, automatic shifts with a
    shift time, driveline efficiency and loads consistent with the motion
    equation, each switchable in :class:`AccelerationOptions`. With every
    extension off it is the published model.

In the corrected model the acceleration depends on speed alone within a phase
(one gear, or one shift), so time is the quadrature t(V) = int m dV / (S - R)
over a speed grid that is clustered where the speed approaches an equilibrium.
That is exact to the grid's resolution, has no step-size instability and is
vectorized over many gearings at once (:func:`simulate_corrected_batch`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .errors import ValidationError
from .machine import rectilinear_body
from .setup import RPM, Engine, Setup

__all__ = ["AccelerationOptions", "AccelerationRun", "Metrics", "LIMITS", "VARIANTS",
           "engine_power", "simulate_published", "simulate_corrected",
           "simulate_corrected_batch", "simulate", "compute_metrics", "traction_threshold",
           "wheelie_threshold"]

VARIANTS = ("published", "corrected")

#: What governs the acceleration at an instant, as stored in ``AccelerationRun.limit``.
LIMITS = ("power", "clutch", "traction", "wheelie", "rev_limiter", "shifting", "drag_equilibrium")

#: Thesis Table 4 splits the rolling resistance as 0.01 N_r + 0.01 N_f in the moment balance.
_TABLE4_ROLLING = 0.01
#: Initial speed of the Simulink model (thesis 1.3). [m/s]
_V0_PUBLISHED = 0.01
#: |a| below this is reported as drag equilibrium. [m/s^2]
_EQUILIBRIUM_ACCEL = 0.05
#: Points of the speed grid per drive phase: uniform part and geometric tail.
_N_UNIFORM, _N_TAIL = 640, 320
#: The geometric tail reaches this fraction of the phase's speed range from its end.
_TAIL_END = 1e-10
_N_SHIFT = 12


@dataclass(frozen=True)
class _Point:
    """The vehicle as the rectilinear equations see it: shared data and one variant's body."""

    wheelbase: float
    drag_area: float
    air_density: float
    rolling_coefficient: float
    gravity: float
    mass: float
    cg_height: float
    cg_from_rear: float
    rear_rolling_radius: float


@dataclass(frozen=True)
class _View:
    """A setup seen by one variant: ``vehicle`` holds that variant's mass, centre and radius."""

    name: str
    vehicle: _Point
    engine: Engine
    transmission: object


def _view(setup, variant: str) -> _View:
    """The published variant reads the thesis's Table 5 values, the corrected one the consistent
    machine (:func:`motodyn_core.machine.rectilinear_body`); nothing else differs."""
    if isinstance(setup, _View):
        return setup
    v = setup.vehicle
    body = rectilinear_body(setup, variant)
    point = _Point(v.wheelbase, v.drag_area, v.air_density, v.rolling_coefficient, v.gravity,
                   body.mass, body.cg_height, body.cg_from_rear, body.rolling_radius)
    return _View(setup.name, point, setup.engine, setup.transmission)


def engine_power(engine: Engine, omega, *, clamp: bool = False):
    """Full-throttle engine power, linear between breakpoints (thesis Table 1).

    Parameters
    ----------
    engine : Engine
        The power curve.
    omega : array_like
        Engine speed. [rad/s]
    clamp : bool, default False
        Clip negative power to zero. The published variant does not: its last
        segment continues above the last breakpoint (MODEL.md 2).

    Returns
    -------
    float or ndarray
        Power, the last segment continued above the last breakpoint. [W]
    """
    w = np.asarray(omega, dtype=float)
    xs = np.asarray(engine.speeds)
    ps = np.asarray(engine.powers)
    p = np.interp(w, xs, ps)
    hi_slope = (ps[-1] - ps[-2]) / (xs[-1] - xs[-2])
    lo_slope = (ps[1] - ps[0]) / (xs[1] - xs[0])
    p = np.where(w > xs[-1], ps[-1] + hi_slope * (w - xs[-1]), p)
    p = np.where(w < xs[0], ps[0] + lo_slope * (w - xs[0]), p)
    if clamp:
        p = np.maximum(p, 0.0)
    return float(p) if p.ndim == 0 else p


def wheelie_threshold(setup: Setup, *, consistent_loads: bool = True, variant: str = "corrected") -> float:
    """Thrust above which the front load of Table 4 turns negative. [N]

    S_w = m g (b + f h) / h, with f = f_w (consistent) or 0.01 (Table 4 as printed); m, b, h
    of the consistent machine (corrected) or of Table 5 (``variant="published"``).
    """
    v = _view(setup, variant).vehicle
    f = v.rolling_coefficient if consistent_loads else _TABLE4_ROLLING
    return v.mass * v.gravity * (v.cg_from_rear + f * v.cg_height) / v.cg_height


def traction_threshold(setup: Setup, friction_coefficient: float, *, consistent_loads: bool = True,
                       variant: str = "corrected") -> float:
    """Largest thrust the rear tyre transmits, S = mu N_r with N_r from the load balance. [N]

    N_r = m g (p - b - f h)/p + S h/p, so S <= mu m g (p - b - f h)/p / (1 - mu h/p); infinite
    when mu h/p >= 1 (the front wheel lifts before the rear tyre slips). m, b, h as in
    :func:`wheelie_threshold`.
    """
    v = _view(setup, variant).vehicle
    f = v.rolling_coefficient if consistent_loads else _TABLE4_ROLLING
    p, b, h, mu = v.wheelbase, v.cg_from_rear, v.cg_height, friction_coefficient
    if mu * h / p >= 1.0:
        return math.inf
    return mu * v.mass * v.gravity * (p - b - f * h) / p / (1.0 - mu * h / p)


@dataclass(frozen=True, kw_only=True)
class AccelerationOptions:
    """Switches and parameters of the corrected launch model (MODEL.md 3).

    Each extension defaults to on. :meth:`all_off` gives the published model.

    Attributes
    ----------
    clutch_launch : bool
        Engine held at ``launch_speed`` while the clutch slips; thrust from the
        engine torque through the gearing, so no singularity at V = 0.
    launch_speed : float
        Engine speed held during clutch slip. [rad/s]
    traction_limit : bool
        Thrust at most ``friction_coefficient`` times the rear load.
    friction_coefficient : float
        Tyre-road friction coefficient mu. [-]
    wheelie_limit : bool
        True: the rider trims the throttle so that the front load stays >= 0.
        False: a negative front load is reported as a wheelie.
    rev_limiter : bool
        Power cut at the engine's ``rev_limit``: speed holds there in top gear.
    shifting : bool
        Shift up through the gears from ``start_gear``.
    shift_speed : float or None
        Engine speed at which to shift [rad/s]; None shifts where the next gear
        gives more thrust (the crossing of the thrust curves), at the latest at
        the rev limit.
    shift_time : float
        Time with zero thrust at each shift. [s]
    driveline_losses : bool
        Multiply engine power by the transmission's efficiency.
    consistent_loads : bool
        Front load with the rolling resistance of the motion equation,
        N_f = m g (b + f_w h)/p - S h/p; False uses Table 4's 0.01 h.
    start_gear : int
        Gear at t = 0 (1-based).
    duration : float
        Simulated time. [s]
    time_step : float
        Output interval. [s]
    """

    clutch_launch: bool = True
    launch_speed: float = 8000 * RPM
    traction_limit: bool = True
    friction_coefficient: float = 1.2
    wheelie_limit: bool = True
    rev_limiter: bool = True
    shifting: bool = True
    shift_speed: float | None = None
    shift_time: float = 0.1
    driveline_losses: bool = True
    consistent_loads: bool = True
    start_gear: int = 1
    duration: float = 30.0
    time_step: float = 0.01

    def __post_init__(self) -> None:
        for name in ("clutch_launch", "traction_limit", "wheelie_limit", "rev_limiter",
                     "shifting", "driveline_losses", "consistent_loads"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise ValidationError(f"{name} must be true or false, got {getattr(self, name)!r}",
                                      field=name, value=getattr(self, name))
        _positive("launch_speed", self.launch_speed, "rad/s", 50.0, 3000.0)
        _positive("friction_coefficient", self.friction_coefficient, "", 0.05, 3.0)
        if self.shift_speed is not None:
            _positive("shift_speed", self.shift_speed, "rad/s", 50.0, 3000.0)
        _positive("shift_time", self.shift_time, "s", 0.0, 2.0)
        _positive("duration", self.duration, "s", 0.5, 600.0)
        _positive("time_step", self.time_step, "s", 1e-3, 1.0)
        if self.duration / self.time_step > 200_000:
            raise ValidationError(f"duration/time_step = {self.duration / self.time_step:.0f} "
                                  "samples; allowed at most 200000", field="time_step")
        if isinstance(self.start_gear, bool) or not isinstance(self.start_gear, (int, np.integer)):
            raise ValidationError(f"start_gear must be a whole number, got {self.start_gear!r}",
                                  field="start_gear", value=self.start_gear)

    @classmethod
    def all_off(cls, **overrides) -> "AccelerationOptions":
        """Every extension off: the published model, run by the corrected code."""
        base = dict(clutch_launch=False, traction_limit=False, wheelie_limit=False,
                    rev_limiter=False, shifting=False, driveline_losses=False,
                    consistent_loads=False)
        base.update(overrides)
        return cls(**base)


def _positive(name: str, value, unit: str, lo: float, hi: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(value) or not lo <= value <= hi:
        raise ValidationError(f"{name} = {value!r} {unit} is out of range: allowed {lo:g} to {hi:g} "
                              f"{unit}".replace("  ", " "), field=name, value=value, unit=unit,
                              allowed=f"{lo:g} to {hi:g} {unit}")


@dataclass(frozen=True)
class AccelerationRun:
    """Time series of one run, on a uniform time grid; every array has shape (n,).

    Attributes
    ----------
    variant : str
        ``"published"`` or ``"corrected"``.
    setup_name : str
    options : AccelerationOptions or None
        The corrected model's options; None for the published variant.
    time : ndarray [s]
    speed : ndarray [m/s]
    acceleration : ndarray [m/s^2]
    drag : ndarray
        Aerodynamic drag. [N]
    rolling_resistance : ndarray [N]
    engine_force : ndarray
        Driving force S at the rear contact (after any limit). [N]
    front_load, rear_load : ndarray
        Vertical loads; a negative front load is a wheelie. [N]
    gear : ndarray of int
    engine_speed : ndarray [rad/s]
    limit : ndarray of str
        What governs the acceleration, one of :data:`LIMITS`.
    """

    variant: str
    setup_name: str
    options: AccelerationOptions | None
    time: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray
    drag: np.ndarray
    rolling_resistance: np.ndarray
    engine_force: np.ndarray
    front_load: np.ndarray
    rear_load: np.ndarray
    gear: np.ndarray
    engine_speed: np.ndarray
    limit: np.ndarray
    top_speed: float = field(default=math.nan)
    top_speed_gear: int = 0
    top_speed_engine_speed: float = math.nan
    top_speed_limit: str = ""


@dataclass(frozen=True)
class Metrics:
    """Standard performance figures of a run (SI; None where not reached).

    Attributes
    ----------
    top_speed : float
        Terminal speed of the run's last gear, drag- or rev-limited. [m/s]
    top_speed_gear : int
    top_speed_engine_speed : float [rad/s]
    top_speed_limit : str
        ``"drag_equilibrium"`` or ``"rev_limiter"``.
    max_speed : float
        Highest speed within the simulated time. [m/s]
    time_0_100, time_0_200 : float or None
        Time to 100 and 200 km/h. [s]
    time_eighth_mile, trap_speed_eighth_mile : float or None
        Time to 201.168 m and the speed there. [s], [m/s]
    time_quarter_mile, trap_speed_quarter_mile : float or None
        Time to 402.336 m and the speed there. [s], [m/s]
    wheelie_time : float
        Time with the front load at or below zero. [s]
    """

    top_speed: float
    top_speed_gear: int
    top_speed_engine_speed: float
    top_speed_limit: str
    max_speed: float
    time_0_100: float | None
    time_0_200: float | None
    time_eighth_mile: float | None
    trap_speed_eighth_mile: float | None
    time_quarter_mile: float | None
    trap_speed_quarter_mile: float | None
    wheelie_time: float


# ---------------------------------------------------------------- published

def simulate_published(setup: Setup, gear: int, *, duration: float = 30.0, time_step: float = 0.01,
                       rtol: float = 1e-9, atol: float = 1e-9) -> AccelerationRun:
    """The thesis's rectilinear_motion.mdl in one gear (MODEL.md 2).

    m dV/dt = P(omega)/V - 1/2 rho C_D A V^2 - f_w m g, omega = V/r * i_gear * i_primary
    * i_final, V(0) = 0.01 m/s; loads N_f = m g (b + 0.01 h)/p - S h/p, N_r = m g - N_f
    (Table 4, b from the rear contact).

    Parameters
    ----------
    setup : Setup
    gear : int
        Selected gear, 1-based (Table 2's "(39/15)_Gear" is a typo for this gear's ratio).
    duration : float, default 30
        Stop time of the thesis (1.7). [s]
    time_step : float, default 0.01
        Output interval of the thesis's To-workspace blocks. [s]
    rtol, atol : float
        Tolerances of scipy's DOP853; the defaults are converged (see tests).

    Returns
    -------
    AccelerationRun
        With ``variant="published"``; ``limit`` is ``"power"`` or ``"drag_equilibrium"``.
    """
    _check_gear(setup, gear)
    setup = _view(setup, "published")
    opts = AccelerationOptions.all_off(duration=duration, time_step=time_step, start_gear=gear)
    v, eng = setup.vehicle, setup.engine
    ratio = setup.transmission.overall_ratio(gear) / v.rear_rolling_radius
    m, k_drag, rolling = v.mass, 0.5 * v.air_density * v.drag_area, v.rolling_coefficient * v.mass * v.gravity
    xs = np.asarray(eng.speeds)
    ps = np.asarray(eng.powers)
    hi_slope = (ps[-1] - ps[-2]) / (xs[-1] - xs[-2])
    x_last, p_last = float(xs[-1]), float(ps[-1])

    # A scalar twin of engine_power: the integrator calls this thousands of times, and numpy's
    # per-call overhead on one value would double the run time.
    def rhs(_t, y):
        speed = y[0]
        w = speed * ratio
        p = p_last + hi_slope * (w - x_last) if w > x_last else float(np.interp(w, xs, ps))
        return [(p / speed - k_drag * speed * speed - rolling) / m]

    t = _time_grid(duration, time_step)
    sol = solve_ivp(rhs, (0.0, t[-1]), [_V0_PUBLISHED], method="DOP853", t_eval=t,
                    rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover - DOP853 does not fail on this smooth problem
        raise ValidationError(f"integration failed: {sol.message}")
    speed = sol.y[0]
    gears = np.full(t.shape, gear)
    return _assemble(setup, opts, "published", t, speed, gears, np.zeros(t.shape, bool),
                     np.zeros(t.shape, bool), *_terminal(setup, opts, gear, _V0_PUBLISHED))


# ---------------------------------------------------------------- shared physics

def _forces(setup: Setup, opts: AccelerationOptions, speed, ratio, launching):
    """Driving force, its governing limit and the resistance at ``speed``.

    ``ratio`` is the overall ratio divided by the rolling radius [1/m], so that
    omega = V * ratio; ``launching`` marks the start gear before the clutch engages.
    Returns (S, limit code index, resistance) arrays.
    """
    v, eng = setup.vehicle, setup.engine
    speed = np.asarray(speed, dtype=float)
    eta = setup.transmission.efficiency if opts.driveline_losses else 1.0
    w = speed * ratio
    slipping = launching & opts.clutch_launch & (w < opts.launch_speed)
    w_engine = np.where(slipping, opts.launch_speed, w)
    power = engine_power(eng, w_engine) * eta
    # Thrust from torque: S = T * ratio with T = P/omega_engine; equals P/V without slip.
    with np.errstate(divide="ignore", invalid="ignore"):
        thrust = np.where(slipping, power / w_engine * ratio, power / np.maximum(speed, 1e-300))
    code = np.where(slipping, LIMITS.index("clutch"), LIMITS.index("power"))
    s = thrust
    if opts.traction_limit:
        s_traction = traction_threshold(setup, opts.friction_coefficient,
                                        consistent_loads=opts.consistent_loads)
        code = np.where(s > s_traction, LIMITS.index("traction"), code)
        s = np.minimum(s, s_traction)
    if opts.wheelie_limit:
        s_wheelie = wheelie_threshold(setup, consistent_loads=opts.consistent_loads)
        code = np.where(s > s_wheelie, LIMITS.index("wheelie"), code)
        s = np.minimum(s, s_wheelie)
    resistance = 0.5 * v.air_density * v.drag_area * speed ** 2 + v.rolling_coefficient * v.mass * v.gravity
    return s, code, resistance


def _accel(setup, opts, speed, ratio, launching):
    s, _, r = _forces(setup, opts, speed, ratio, launching)
    return (s - r) / setup.vehicle.mass


def _time_grid(duration: float, time_step: float) -> np.ndarray:
    n = int(round(duration / time_step))
    return np.arange(n + 1) * time_step


def _check_gear(setup: Setup, gear) -> None:
    n = len(setup.transmission.gears)
    if isinstance(gear, bool) or not isinstance(gear, (int, np.integer)) or not 1 <= gear <= n:
        raise ValidationError(f"gear = {gear!r} does not exist: allowed 1 to {n}", field="gear",
                              value=gear, allowed=f"1 to {n}")


def _omega_cap(setup: Setup, opts: AccelerationOptions) -> float:
    """Highest engine speed a phase may reach. [rad/s]"""
    if opts.rev_limiter:
        return setup.engine.rev_limit
    # Without limiter: where the continued power curve reaches zero, or 3000 rad/s.
    xs, ps = setup.engine.speeds, setup.engine.powers
    slope = (ps[-1] - ps[-2]) / (xs[-1] - xs[-2])
    zero = xs[-1] - ps[-1] / slope if slope < 0 else 3000.0
    return float(min(max(zero, xs[-1]), 3000.0))


def _first_root(setup, opts, ratio, launching, v_lo, v_hi, n_scan=256):
    """First speed in [v_lo, v_hi] where the acceleration reaches zero, per row.

    Returns (root, found). Rows without a sign change return v_hi, False.
    """
    u = np.linspace(0.0, 1.0, n_scan)
    grid = v_lo[:, None] + (v_hi - v_lo)[:, None] * u
    a = _accel(setup, opts, grid, ratio[:, None], launching[:, None])
    nonpos = a <= 0.0
    found = nonpos.any(axis=1)
    j = np.where(found, np.argmax(nonpos, axis=1), n_scan - 1)
    lo = grid[np.arange(len(j)), np.maximum(j - 1, 0)]
    hi = grid[np.arange(len(j)), j]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        pos = _accel(setup, opts, mid, ratio, launching) > 0.0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    return np.where(found, hi, v_hi), found


def _coast(setup: Setup, speed0, t):
    """Speed after coasting for time t with zero thrust: dV/dt = -(alpha V^2 + beta). [m/s]"""
    v = setup.vehicle
    alpha = 0.5 * v.air_density * v.drag_area / v.mass
    beta = v.rolling_coefficient * v.gravity
    if beta == 0.0:
        return speed0 / (1.0 + alpha * speed0 * t)
    k = math.sqrt(alpha / beta)
    arg = np.arctan(speed0 * k) - math.sqrt(alpha * beta) * t
    return np.maximum(np.tan(np.maximum(arg, 0.0)) / k, 0.0)


def _shift_speeds(setup, opts, ratios):
    """Road speed at which each gear hands over to the next, shape (rows, gears-1). [m/s]"""
    n_gears = ratios.shape[1]
    cap = _omega_cap(setup, opts)
    out = np.empty((ratios.shape[0], n_gears - 1))
    for k in range(n_gears - 1):
        v_cap = min(cap, setup.engine.rev_limit) / ratios[:, k]
        if opts.shift_speed is not None:
            out[:, k] = opts.shift_speed / ratios[:, k]
            continue
        # The crossing of adjacent gears' engine thrust: shift where gear k+1 pulls harder.
        u = np.linspace(0.3, 1.0, 400)
        grid = v_cap[:, None] * u
        thrust_k = engine_power(setup.engine, grid * ratios[:, k, None], clamp=True) / grid
        thrust_n = engine_power(setup.engine, grid * ratios[:, k + 1, None], clamp=True) / grid
        better = thrust_n >= thrust_k
        j = np.argmax(better, axis=1)
        out[:, k] = np.where(better.any(axis=1), grid[np.arange(len(j)), j], v_cap)
    return out


# ---------------------------------------------------------------- corrected

@dataclass(frozen=True)
class _Phases:
    """Internal (time, speed) samples of every row, with each sample's gear and kind."""

    t: np.ndarray          # (rows, n)
    v: np.ndarray          # (rows, n)
    gear: np.ndarray       # (rows, n) int, 1-based
    shifting: np.ndarray   # (rows, n) bool
    launching: np.ndarray  # (rows, n) bool
    terminal_speed: np.ndarray
    terminal_gear: np.ndarray
    terminal_rev: np.ndarray  # True: rev-limited, False: drag equilibrium


def _phases(setup: Setup, opts: AccelerationOptions, final_ratio: np.ndarray) -> _Phases:
    """Build every row's phase sequence by quadrature (vectorized over rows)."""
    tr, v = setup.transmission, setup.vehicle
    rows = final_ratio.shape[0]
    gear_r = np.asarray(tr.gear_ratios)
    ratios = gear_r[None, :] * tr.primary_ratio * final_ratio[:, None] / v.rear_rolling_radius
    n_gears = len(gear_r)
    g0 = opts.start_gear
    last_gear = n_gears if opts.shifting else g0
    shift_v = _shift_speeds(setup, opts, ratios) if n_gears > 1 else np.zeros((rows, 0))
    cap = _omega_cap(setup, opts)

    s_uni = np.linspace(1.0, 0.05, _N_UNIFORM)
    s_tail = np.geomspace(0.05, _TAIL_END, _N_TAIL + 1)[1:]
    s_eq = np.concatenate([s_uni, s_tail])
    s_lin = np.linspace(1.0, 0.0, _N_UNIFORM + _N_TAIL)

    t_parts, v_parts, g_parts, sh_parts, la_parts = [], [], [], [], []
    t_now = np.zeros(rows)
    v_now = np.full(rows, 0.0 if opts.clutch_launch else _V0_PUBLISHED)
    active = np.ones(rows, bool)
    term_v = np.zeros(rows)
    term_g = np.full(rows, g0)
    term_rev = np.zeros(rows, bool)
    for gear in range(g0, last_gear + 1):
        k = gear - 1
        ratio = ratios[:, k]
        launching = np.full(rows, gear == g0)
        v_cap = cap / ratio
        can_shift = gear < last_gear
        v_shift = shift_v[:, k] if can_shift else np.full(rows, np.inf)
        if can_shift:
            # Shift only into a gear that still accelerates (else stay and run to the end).
            nxt = _accel(setup, opts, np.minimum(v_shift, v_cap), ratios[:, k + 1], np.zeros(rows, bool))
            v_shift = np.where(nxt > 0.0, v_shift, np.inf)
        v_target = np.minimum(np.maximum(np.minimum(v_shift, v_cap), v_now), v_cap)
        a_start = _accel(setup, opts, v_now, ratio, launching)
        root, found = _first_root(setup, opts, ratio, launching, v_now, np.maximum(v_target, v_now))
        stuck = a_start <= 0.0
        ends_eq = found | stuck
        v_end = np.where(stuck, v_now, np.where(found, root, v_target))
        ends_shift = ~ends_eq & (v_shift <= v_cap) & can_shift
        terminal = active & ~ends_shift
        term_v = np.where(terminal, v_end, term_v)
        term_g = np.where(terminal, gear, term_g)
        term_rev = np.where(terminal, ~ends_eq, term_rev)

        s = np.where(ends_eq[:, None], s_eq[None, :], s_lin[None, :])
        grid = v_end[:, None] - (v_end - v_now)[:, None] * s
        a = _accel(setup, opts, grid, ratio[:, None], launching[:, None])
        inv = 1.0 / np.maximum(a, 1e-12)
        dt = 0.5 * (inv[:, 1:] + inv[:, :-1]) * np.diff(grid, axis=1)
        t_phase = t_now[:, None] + np.concatenate([np.zeros((rows, 1)), np.cumsum(dt, axis=1)], axis=1)
        t_phase = np.where(active[:, None], t_phase, t_now[:, None])
        grid = np.where(active[:, None], grid, v_now[:, None])
        t_parts.append(t_phase)
        v_parts.append(grid)
        g_parts.append(np.full(grid.shape, gear))
        sh_parts.append(np.zeros(grid.shape, bool))
        la_parts.append(np.broadcast_to(launching[:, None], grid.shape))
        t_now = np.where(active, t_phase[:, -1], t_now)
        v_now = np.where(active, v_end, v_now)
        active = active & ends_shift
        if can_shift:
            tau = np.linspace(0.0, opts.shift_time, _N_SHIFT)
            v_coast = _coast(setup, v_now[:, None], tau[None, :])
            t_coast = t_now[:, None] + tau[None, :]
            t_parts.append(np.where(active[:, None], t_coast, t_now[:, None]))
            v_parts.append(np.where(active[:, None], v_coast, v_now[:, None]))
            g_parts.append(np.full(v_coast.shape, gear))
            sh_parts.append(np.broadcast_to(active[:, None], v_coast.shape).copy())
            la_parts.append(np.zeros(v_coast.shape, bool))
            t_now = np.where(active, t_coast[:, -1], t_now)
            v_now = np.where(active, v_coast[:, -1], v_now)
        if not active.any():
            break
    return _Phases(np.concatenate(t_parts, axis=1), np.concatenate(v_parts, axis=1),
                   np.concatenate(g_parts, axis=1), np.concatenate(sh_parts, axis=1),
                   np.concatenate(la_parts, axis=1), term_v, term_g, term_rev)


def _resample(ph: _Phases, t: np.ndarray, row: int):
    """One row's speed, gear and flags on the output grid."""
    tp, vp = ph.t[row], ph.v[row]
    speed = np.interp(t, tp, vp, right=ph.terminal_speed[row])
    # The sample in force at each output time: the last internal sample not after it.
    idx = np.clip(np.searchsorted(tp, t, side="right") - 1, 0, tp.size - 1)
    # A shift sample governs the interval up to the next sample only if the next is a shift too.
    nxt = np.minimum(idx + 1, tp.size - 1)
    shifting = ph.shifting[row, idx] & ph.shifting[row, nxt] & (t < tp[-1])
    return speed, ph.gear[row, idx], shifting, ph.launching[row, idx]


def simulate_corrected(setup: Setup, options: AccelerationOptions | None = None) -> AccelerationRun:
    """The corrected launch model of MODEL.md 3 (see :class:`AccelerationOptions`).

    Returns
    -------
    AccelerationRun
        With ``variant="corrected"``, the options used, and the terminal
        (top) speed of the last gear reached.

    Raises
    ------
    ValidationError
        For a start gear that does not exist, a shift or launch engine speed at or
        above the rev limit, or a launch speed below the first power breakpoint.
    """
    opts = options or AccelerationOptions()
    _check_options(setup, opts)
    setup = _view(setup, "corrected")
    ph = _phases(setup, opts, np.array([setup.transmission.final_ratio]))
    t = _time_grid(opts.duration, opts.time_step)
    speed, gear, shifting, launching = _resample(ph, t, 0)
    terminal = (float(ph.terminal_speed[0]), int(ph.terminal_gear[0]), bool(ph.terminal_rev[0]))
    return _assemble(setup, opts, "corrected", t, speed, gear, shifting, launching,
                     *terminal)


def simulate_corrected_batch(setup: Setup, front_sprockets, rear_sprockets,
                             options: AccelerationOptions | None = None) -> dict:
    """Corrected runs for many sprocket pairs in one vectorized solve.

    Parameters
    ----------
    setup : Setup
    front_sprockets, rear_sprockets : array_like of int
        Tooth counts, broadcast together (e.g. a column and a row for a grid).
    options : AccelerationOptions, optional

    Returns
    -------
    dict of ndarray, each of the broadcast shape
        ``time_0_100``, ``time_0_200``, ``time_quarter_mile`` [s] (NaN where not
        reached within the duration), ``top_speed`` [m/s], ``top_speed_gear``,
        ``rev_limited`` (bool).
    """
    opts = options or AccelerationOptions()
    _check_options(setup, opts)
    front, rear = np.broadcast_arrays(np.asarray(front_sprockets), np.asarray(rear_sprockets))
    md_f = dataclasses.fields(type(setup.transmission))
    for name, arr in (("front_sprocket", front), ("rear_sprocket", rear)):
        md = next(f.metadata for f in md_f if f.name == name)
        bad = (arr < md["lo"]) | (arr > md["hi"]) | (np.round(arr) != arr)
        if bad.any():
            raise ValidationError(f"transmission.{name} = {arr[bad].flat[0]!r} is out of range: allowed "
                                  f"whole numbers {md['lo']} to {md['hi']}", field=f"transmission.{name}")
    shape = front.shape
    ratio = (rear.astype(float) / front.astype(float)).ravel()
    ph = _phases(_view(setup, "corrected"), opts, ratio)
    t = _time_grid(opts.duration, opts.time_step)
    speeds = np.stack([np.interp(t, ph.t[i], ph.v[i], right=ph.terminal_speed[i])
                       for i in range(ratio.size)])
    dist = _cumtrapz(speeds, t)
    out = {
        "time_0_100": _first_crossing(t, speeds, 100 / 3.6),
        "time_0_200": _first_crossing(t, speeds, 200 / 3.6),
        "time_quarter_mile": _first_crossing(t, dist, 402.336),
        "top_speed": ph.terminal_speed,
        "top_speed_gear": ph.terminal_gear,
        "rev_limited": ph.terminal_rev,
    }
    return {k: np.asarray(val).reshape(shape) for k, val in out.items()}


def _check_options(setup: Setup, opts: AccelerationOptions) -> None:
    _check_gear(setup, opts.start_gear)
    limit = setup.engine.rev_limit
    if opts.shift_speed is not None and opts.shift_speed > limit:
        raise ValidationError(f"shift engine speed {opts.shift_speed / RPM:.0f} rpm is above the rev "
                              f"limit {limit / RPM:.0f} rpm", field="shift_speed",
                              value=opts.shift_speed, unit="rad/s", allowed=f"up to {limit:g} rad/s")
    if opts.clutch_launch and opts.launch_speed >= limit:
        raise ValidationError(f"launch engine speed {opts.launch_speed / RPM:.0f} rpm is not below the "
                              f"rev limit {limit / RPM:.0f} rpm", field="launch_speed",
                              value=opts.launch_speed, unit="rad/s", allowed=f"below {limit:g} rad/s")


def _terminal(setup: Setup, opts: AccelerationOptions, gear: int, v0: float):
    ratio = np.array([setup.transmission.overall_ratio(gear) / setup.vehicle.rear_rolling_radius])
    cap = _omega_cap(setup, opts) / ratio
    root, found = _first_root(setup, opts, ratio, np.zeros(1, bool), np.array([v0]), cap)
    return float(root[0]), gear, not bool(found[0])


# ---------------------------------------------------------------- assembly and metrics

def _assemble(setup, opts, variant, t, speed, gear, shifting, launching,
              top_speed, top_gear, top_rev) -> AccelerationRun:
    """Every output series from speed and gear, with the same forces as the integrator."""
    v, tr = setup.vehicle, setup.transmission
    gear_r = np.asarray(tr.gear_ratios)
    ratio = gear_r[gear - 1] * tr.primary_ratio * tr.final_ratio / v.rear_rolling_radius
    s, code, resistance = _forces(setup, opts, speed, ratio, launching)
    w = np.where(launching & opts.clutch_launch, np.maximum(speed * ratio, opts.launch_speed), speed * ratio)
    at_limiter = opts.rev_limiter & (speed >= top_speed * (1 - 1e-9)) & top_rev & (gear == top_gear)
    s = np.where(shifting, 0.0, np.where(at_limiter, resistance, s))
    code = np.where(shifting, LIMITS.index("shifting"), np.where(at_limiter, LIMITS.index("rev_limiter"), code))
    accel = (s - resistance) / v.mass
    code = np.where((np.abs(accel) < _EQUILIBRIUM_ACCEL) & ~shifting & ~at_limiter,
                    LIMITS.index("drag_equilibrium"), code)
    drag = 0.5 * v.air_density * v.drag_area * speed ** 2
    f_load = v.rolling_coefficient if opts.consistent_loads else _TABLE4_ROLLING
    mg = v.mass * v.gravity
    front = mg * (v.cg_from_rear + f_load * v.cg_height) / v.wheelbase - s * v.cg_height / v.wheelbase
    return AccelerationRun(
        variant=variant, setup_name=setup.name, options=None if variant == "published" else opts,
        time=t, speed=speed, acceleration=accel, drag=drag,
        rolling_resistance=np.full(t.shape, v.rolling_coefficient * mg), engine_force=s,
        front_load=front, rear_load=mg - front, gear=np.asarray(gear, dtype=int), engine_speed=w,
        limit=np.asarray(LIMITS)[code], top_speed=top_speed, top_speed_gear=int(top_gear),
        top_speed_engine_speed=top_speed * float(gear_r[top_gear - 1] * tr.primary_ratio * tr.final_ratio
                                                 / v.rear_rolling_radius),
        top_speed_limit="rev_limiter" if top_rev else "drag_equilibrium")


def _cumtrapz(y, t):
    d = 0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(t)
    return np.concatenate([np.zeros(y.shape[:-1] + (1,)), np.cumsum(d, axis=-1)], axis=-1)


def _first_crossing(t, y, level):
    """First time each row of y reaches ``level``, linearly interpolated; NaN if never."""
    y = np.atleast_2d(y)
    above = y >= level
    hit = above.any(axis=1)
    j = np.argmax(above, axis=1)
    j0 = np.maximum(j - 1, 0)
    r = np.arange(y.shape[0])
    y0, y1 = y[r, j0], y[r, j]
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.where(y1 > y0, (level - y0) / (y1 - y0), 0.0)
    out = np.where(j == 0, t[0], t[j0] + frac * (t[j] - t[j0]))
    return np.where(hit, out, np.nan)


def compute_metrics(run: AccelerationRun) -> Metrics:
    """Standard figures from a run's own time series (so the two always agree)."""
    t, v = run.time, run.speed
    x = _cumtrapz(v, t)

    def when(y, level):
        val = float(_first_crossing(t, y, level)[0])
        return None if math.isnan(val) else val

    def speed_at(time):
        return None if time is None else float(np.interp(time, t, v))

    t8, t4 = when(x, 201.168), when(x, 402.336)
    dt = np.diff(t, append=t[-1])
    wheelie = float(np.sum(dt[run.front_load <= 1e-6 * run.rear_load.max()]))
    return Metrics(top_speed=run.top_speed, top_speed_gear=run.top_speed_gear,
                   top_speed_engine_speed=run.top_speed_engine_speed,
                   top_speed_limit=run.top_speed_limit, max_speed=float(v.max()),
                   time_0_100=when(v, 100 / 3.6), time_0_200=when(v, 200 / 3.6),
                   time_eighth_mile=t8, trap_speed_eighth_mile=speed_at(t8),
                   time_quarter_mile=t4, trap_speed_quarter_mile=speed_at(t4),
                   wheelie_time=wheelie)


def simulate(setup: Setup, variant: str, *, gear: int = 1,
             options: AccelerationOptions | None = None) -> AccelerationRun:
    """Run either variant; ``variant`` is checked so the two cannot be mixed silently.

    For ``"published"`` only ``gear`` and the options' duration and time step are
    used; for ``"corrected"``, ``gear`` is the start gear unless ``options`` is given.
    """
    if variant not in VARIANTS:
        raise ValidationError(f"variant = {variant!r}: allowed {', '.join(VARIANTS)}",
                              field="variant", value=variant, allowed=", ".join(VARIANTS))
    if variant == "published":
        o = options or AccelerationOptions()
        return simulate_published(setup, gear, duration=o.duration, time_step=o.time_step)
    return simulate_corrected(setup, options or AccelerationOptions(start_gear=gear))
