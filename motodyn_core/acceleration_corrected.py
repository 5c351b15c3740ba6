"""The corrected launch model: clutch, limits, rev limiter, shifts (docs/model/rectilinear.md 3).

The thesis's machine with clutch slip at launch, traction and wheelie limits, rev limiter,
automatic shifts with a shift time, driveline efficiency and loads consistent with the motion
equation, each switchable in :class:`~motodyn_core.acceleration.AccelerationOptions`, on the
consistent machine (:func:`motodyn_core.machine.mass_properties`). With every extension off it
is the published model on that machine.

Within a phase (one gear, or one shift) the acceleration depends on speed alone, so time is the
quadrature t(V) = int m dV / (S - R) over a speed grid that is clustered where the speed
approaches an equilibrium. That has no step-size instability and is vectorized over many
gearings at once (:func:`simulate_corrected_batch`); the tests check it against ``solve_ivp``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from . import acceleration as acc
from .acceleration import LIMITS, AccelerationOptions, AccelerationRun
from .driveline import best_shift_speeds, engine_nodes, overall_ratios, power_curve_end, wheel_thrust
from .errors import ValidationError
from .setup import Engine, Setup, Vehicle
from .units import KMH, QUARTER_MILE, RPM

__all__ = ["simulate_corrected", "simulate_corrected_batch", "gear_top_speeds"]

#: Initial speed without clutch slip: the published model's (thesis 1.3). [m/s]
_V0_NO_CLUTCH = 0.01
#: Points of the speed grid per drive phase: uniform part and geometric tail.
_N_UNIFORM, _N_TAIL = 640, 320
#: The geometric tail reaches this fraction of the phase's speed range from its end.
_TAIL_END = 1e-10
#: Points of each shift's coast.
_N_SHIFT = 12


@dataclass(frozen=True)
class _Equation:
    """The constants of the corrected motion equation for one setup and one set of options."""

    vehicle: Vehicle
    engine: Engine
    mass: float            # [kg]
    cg_from_rear: float    # [m]
    cg_height: float       # [m]
    rolling_radius: float  # [m]
    efficiency: float      # [-]
    s_traction: float      # [N], inf when off
    s_wheelie: float       # [N], inf when off
    f_load: float          # rolling coefficient of the load formula [-]
    omega_cap: float       # highest engine speed of a phase [rad/s]


def _equation(setup: Setup, opts: AccelerationOptions) -> _Equation:
    body = acc.body_of(setup, "corrected")
    v = setup.vehicle
    f = acc.load_rolling(v, opts.consistent_loads)
    if opts.rev_limiter:
        cap = setup.engine.rev_limit
    else:
        # Without the limiter: up to the continued curve's zero; a curve whose last piece does not
        # fall ends at its last breakpoint, and a run that reaches it is refused (_phases).
        end = power_curve_end(setup.engine)
        cap = end if math.isfinite(end) else setup.engine.speeds[-1]
    return _Equation(
        vehicle=v, engine=setup.engine, mass=body.mass, cg_from_rear=body.cg_from_rear,
        cg_height=body.cg_height, rolling_radius=body.rolling_radius,
        efficiency=setup.transmission.efficiency if opts.driveline_losses else 1.0,
        s_traction=(acc.traction_force(v, body, opts.friction_coefficient, f) if opts.traction_limit
                    else math.inf),
        s_wheelie=acc.wheelie_force(v, body, f) if opts.wheelie_limit else math.inf,
        f_load=f, omega_cap=float(cap))


def _forces(eq: _Equation, opts: AccelerationOptions, speed, ratio, launching):
    """Driving force, its governing limit and the resistance at ``speed``.

    ``ratio`` is omega / V [rad/m]; ``launching`` marks the start gear before the clutch
    engages. Returns (S, limit code index, resistance) arrays.
    """
    speed = np.asarray(speed, dtype=float)
    launch = np.where(launching & opts.clutch_launch, opts.launch_speed, 0.0)
    s, _, slipping = wheel_thrust(eq.engine, speed, ratio, efficiency=eq.efficiency, launch_speed=launch)
    code = np.where(slipping, LIMITS.index("clutch"), LIMITS.index("power"))
    if opts.traction_limit:
        code = np.where(s > eq.s_traction, LIMITS.index("traction"), code)
        s = np.minimum(s, eq.s_traction)
    if opts.wheelie_limit:
        code = np.where(s > eq.s_wheelie, LIMITS.index("wheelie"), code)
        s = np.minimum(s, eq.s_wheelie)
    return s, code, acc.road_load(eq.vehicle, eq.mass, speed)


def _accel(eq, opts, speed, ratio, launching):
    s, _, r = _forces(eq, opts, speed, ratio, launching)
    return (s - r) / eq.mass


def _root(eq, opts, ratio, launching, v_lo, v_hi):
    """First equilibrium in [v_lo, v_hi] per row (:func:`motodyn_core.acceleration.first_root`)."""
    nodes = np.concatenate([engine_nodes(eq.engine)[None, :], [[opts.launch_speed]]], axis=1) / ratio[:, None]
    return acc.first_root(lambda grid: _accel(eq, opts, grid, ratio[:, None], launching[:, None]),
                          v_lo, v_hi, nodes)


def _coast(eq: _Equation, speed0, t):
    """Speed after coasting for time t with zero thrust: dV/dt = -(alpha V^2 + beta). [m/s]"""
    v = eq.vehicle
    alpha = 0.5 * v.air_density * v.drag_area / eq.mass
    beta = v.rolling_coefficient * v.gravity
    if beta == 0.0:
        return speed0 / (1.0 + alpha * speed0 * t)
    k = math.sqrt(alpha / beta)
    arg = np.arctan(speed0 * k) - math.sqrt(alpha * beta) * t
    return np.maximum(np.tan(np.maximum(arg, 0.0)) / k, 0.0)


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


def _phases(setup: Setup, eq: _Equation, opts: AccelerationOptions, ratios: np.ndarray) -> _Phases:
    """Build every row's phase sequence by quadrature (vectorized over rows); ratios (rows, gears)."""
    rows, n_gears = ratios.shape
    g0 = opts.start_gear
    last_gear = n_gears if opts.shifting else g0
    shift_v = (best_shift_speeds(eq.engine, ratios, setup.engine.rev_limit, opts.shift_speed)
               if n_gears > 1 else np.zeros((rows, 0)))
    cap = eq.omega_cap

    s_uni = np.linspace(1.0, 0.05, _N_UNIFORM)
    s_tail = np.geomspace(0.05, _TAIL_END, _N_TAIL + 1)[1:]
    s_eq = np.concatenate([s_uni, s_tail])
    s_lin = np.linspace(1.0, 0.0, _N_UNIFORM + _N_TAIL)

    t_parts, v_parts, g_parts, sh_parts, la_parts = [], [], [], [], []
    t_now = np.zeros(rows)
    v_now = np.full(rows, 0.0 if opts.clutch_launch else _V0_NO_CLUTCH)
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
            nxt = _accel(eq, opts, np.minimum(v_shift, v_cap), ratios[:, k + 1], np.zeros(rows, bool))
            v_shift = np.where(nxt > 0.0, v_shift, np.inf)
        v_target = np.minimum(np.maximum(np.minimum(v_shift, v_cap), v_now), v_cap)
        a_start = _accel(eq, opts, v_now, ratio, launching)
        root, found = _root(eq, opts, ratio, launching, v_now, np.maximum(v_target, v_now))
        stuck = a_start <= 0.0
        ends_eq = found | stuck
        v_end = np.where(stuck, v_now, np.where(found, root, v_target))
        ends_shift = ~ends_eq & (v_shift <= v_cap) & can_shift
        terminal = active & ~ends_shift
        if not opts.rev_limiter and np.any(terminal & ~ends_eq):
            raise acc.curve_end_error(eq.engine, gear, "corrected")
        term_v = np.where(terminal, v_end, term_v)
        term_g = np.where(terminal, gear, term_g)
        term_rev = np.where(terminal, ~ends_eq, term_rev)

        s = np.where(ends_eq[:, None], s_eq[None, :], s_lin[None, :])
        grid = v_end[:, None] - (v_end - v_now)[:, None] * s
        a = _accel(eq, opts, grid, ratio[:, None], launching[:, None])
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
            v_coast = _coast(eq, v_now[:, None], tau[None, :])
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


def _check_options(setup: Setup, opts: AccelerationOptions) -> None:
    acc.check_gear(setup, opts.start_gear)
    limit = setup.engine.rev_limit
    if opts.shift_speed is not None and opts.shift_speed > limit:
        raise ValidationError(f"shift engine speed {opts.shift_speed / RPM:.0f} rpm is above the rev "
                              f"limit {limit / RPM:.0f} rpm", field="shift_speed",
                              value=opts.shift_speed, unit="rad/s", allowed=f"up to {limit:g} rad/s")
    if opts.clutch_launch and opts.launch_speed >= limit:
        raise ValidationError(f"launch engine speed {opts.launch_speed / RPM:.0f} rpm is not below the "
                              f"rev limit {limit / RPM:.0f} rpm", field="launch_speed",
                              value=opts.launch_speed, unit="rad/s", allowed=f"below {limit:g} rad/s")


def simulate_corrected(setup: Setup, options: AccelerationOptions | None = None) -> AccelerationRun:
    """The corrected launch model of docs/model/rectilinear.md 3 (see :class:`AccelerationOptions`).

    Parameters
    ----------
    setup : Setup
        Its consistent machine (chassis bodies and tyres), engine and transmission.
    options : AccelerationOptions, optional
        Default: every extension on, start in first gear.

    Returns
    -------
    AccelerationRun
        With ``variant="corrected"``, the options used, and the terminal (top) speed of the last
        gear reached. ``rear_load`` never exceeds the weight; a negative ``front_load`` reports
        a wheelie (only with the wheelie limit off).

    Raises
    ------
    ValidationError
        For a start gear that does not exist, a shift or launch engine speed above the rev
        limit, or, with the rev limiter off, a run that would take the engine above the last
        breakpoint of a power curve whose last piece does not fall.
    """
    opts = options or AccelerationOptions()
    _check_options(setup, opts)
    eq = _equation(setup, opts)
    ratios = overall_ratios(setup.transmission, eq.rolling_radius)[None, :]
    ph = _phases(setup, eq, opts, ratios)
    t = acc.time_grid(opts.duration, opts.time_step)
    speed, gear, shifting, launching = _resample(ph, t, 0)
    return _assemble(eq, opts, setup.name, ratios[0], t, speed, gear, shifting, launching,
                     float(ph.terminal_speed[0]), int(ph.terminal_gear[0]), bool(ph.terminal_rev[0]))


def simulate_corrected_batch(setup: Setup, front_sprockets, rear_sprockets,
                             options: AccelerationOptions | None = None) -> dict:
    """Corrected runs for many sprocket pairs in one vectorized solve.

    Parameters
    ----------
    setup : Setup
    front_sprockets, rear_sprockets : array_like of int
        Tooth counts, broadcast together (e.g. a column and a row for a grid). [teeth]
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
    final = (rear.astype(float) / front.astype(float)).ravel()
    eq = _equation(setup, opts)
    ph = _phases(setup, eq, opts, overall_ratios(setup.transmission, eq.rolling_radius, final))
    t = acc.time_grid(opts.duration, opts.time_step)
    speeds = np.stack([np.interp(t, ph.t[i], ph.v[i], right=ph.terminal_speed[i])
                       for i in range(final.size)])
    dist = acc.cumtrapz(speeds, t)
    out = {
        "time_0_100": acc.first_crossing(t, speeds, 100 * KMH),
        "time_0_200": acc.first_crossing(t, speeds, 200 * KMH),
        "time_quarter_mile": acc.first_crossing(t, dist, QUARTER_MILE),
        "top_speed": ph.terminal_speed,
        "top_speed_gear": ph.terminal_gear,
        "rev_limited": ph.terminal_rev,
    }
    return {k: np.asarray(val).reshape(shape) for k, val in out.items()}


def gear_top_speeds(setup: Setup, options: AccelerationOptions | None = None):
    """Speed each gear settles at from a rolling start, full throttle, without shifting.

    Parameters
    ----------
    setup : Setup
    options : AccelerationOptions, optional
        Rev limiter, driveline losses, traction and wheelie limits as in a run.

    Returns
    -------
    top_speed : ndarray, shape (gears,)
        The first equilibrium above 0.5 m/s, or the rev-limited speed. [m/s]
    rev_limited : ndarray of bool, shape (gears,)

    Raises
    ------
    ValidationError
        As :func:`simulate_corrected` for a curve whose last piece does not fall.
    """
    opts = options or AccelerationOptions()
    eq = _equation(setup, opts)
    r = overall_ratios(setup.transmission, eq.rolling_radius)
    top, found = _root(eq, opts, r, np.zeros(r.size, bool), np.full(r.size, 0.5), eq.omega_cap / r)
    if not opts.rev_limiter and not found.all():
        raise acc.curve_end_error(eq.engine, int(np.argmin(found)) + 1, "corrected")
    return top, ~found


def _assemble(eq: _Equation, opts, name, ratios, t, speed, gear, shifting, launching,
              top_speed, top_gear, top_rev) -> AccelerationRun:
    """Every output series from speed and gear, with the same forces as the quadrature."""
    ratio = ratios[gear - 1]
    s, code, resistance = _forces(eq, opts, speed, ratio, launching)
    w = np.where(launching & opts.clutch_launch, np.maximum(speed * ratio, opts.launch_speed), speed * ratio)
    at_limiter = opts.rev_limiter & (speed >= top_speed * (1 - 1e-9)) & top_rev & (gear == top_gear)
    s = np.where(shifting, 0.0, np.where(at_limiter, resistance, s))
    code = np.where(shifting, LIMITS.index("shifting"), np.where(at_limiter, LIMITS.index("rev_limiter"), code))
    accel = (s - resistance) / eq.mass
    code = np.where((np.abs(accel) < acc.EQUILIBRIUM_ACCEL) & ~shifting & ~at_limiter,
                    LIMITS.index("drag_equilibrium"), code)
    v = eq.vehicle
    drag = 0.5 * v.air_density * v.drag_area * speed ** 2
    mg = eq.mass * v.gravity
    front = acc.front_load(v, eq, s, eq.f_load)
    return AccelerationRun(
        variant="corrected", setup_name=name, options=opts,
        time=t, speed=speed, acceleration=accel, drag=drag,
        rolling_resistance=np.full(t.shape, v.rolling_coefficient * mg), engine_force=s,
        # A lifted front wheel carries nothing: the rear then carries the weight, no more.
        front_load=front, rear_load=mg - np.maximum(front, 0.0), gear=np.asarray(gear, dtype=int),
        engine_speed=w, limit=np.asarray(LIMITS)[code], top_speed=top_speed, top_speed_gear=int(top_gear),
        top_speed_engine_speed=top_speed * float(ratios[top_gear - 1]),
        top_speed_limit="rev_limiter" if top_rev else "drag_equilibrium")
