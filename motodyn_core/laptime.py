"""Quasi-steady lap time on a fixed path (docs/model/laptime.md).

The machine is a point mass that follows the path's stations exactly, at every station in a
steady state of the performance envelope (:mod:`motodyn_core.envelope`):

1. Speed ceiling: V^2 |kappa| = a_y,max(V) solved at each station (bisection on the lateral
   envelope), and at most top gear's rev-limit speed.
2. Forward pass: V_{i+1}^2 = V_i^2 + 2 ds a_drive(V_i, V_i^2 kappa_i), capped by the ceiling.
3. Backward pass: V_i^2 = V_{i+1}^2 + 2 ds a_brake(V_i, V_i^2 kappa_i), solved for V_i by two
   fixed-point steps from V_{i+1} (the second never exceeds the braking envelope's V_i),
   and the smaller of the two passes kept.
4. A closed lap starts at the station with the lowest ceiling; the passes repeat with the
   end speed as the new start speed until the speed at the start line equals the speed at
   the end (within ``tolerance``).

Time over each step is ds / ((V_i + V_{i+1})/2) (constant acceleration over the step). The
passes are Python loops over stations (each step depends on the last); a single lap runs them
on Python floats, a batch over gearings on numpy arrays of the setups
(:func:`lap_times_for_sprockets`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._results import array_equality
from .envelope import (EnvelopeOptions, _both_brakes, _check_range, _engine_thrust, _front_drive,
                       _gear_ratios_over_v, _machine, _Machine, _max_lateral, _rear_traction,
                       _stoppie_binds, _traction_coefficients)
from .errors import ValidationError
from .setup import Setup
from .tracks import Track, sector_bounds
from .turning import roll_angle

__all__ = ["LapOptions", "Lap", "LIMITS", "lap", "solve_path", "lap_times_for_sprockets",
           "lap_times_for_final_ratios"]

#: What binds at a station, as stored in ``Lap.limit``: the lateral envelope at the speed
#: ceiling ("lean", "grip"), braking ("braking_grip", "stoppie"), the rev limiter in top gear
#: ("rev_limit"), or the drive envelope ("power", "traction", "wheelie").
LIMITS = ("power", "traction", "wheelie", "rev_limit", "lean", "grip", "braking_grip", "stoppie")

#: Speed-table step for the engine thrust in the passes. [m/s]
_DV = 0.05
#: Points of the braking-force table over a_y.
_N_BRAKE = 1025
#: Bisection steps for the speed ceiling.
_CEILING_STEPS = 32


@dataclass(frozen=True, kw_only=True)
class LapOptions(EnvelopeOptions):
    """Envelope parameters (see :class:`~motodyn_core.envelope.EnvelopeOptions`) and the solver's.

    Attributes
    ----------
    tolerance : float
        Closure of the lap: the relative difference between the speed at the start line and
        at the end, 1e-12 to 1e-2. [-]
    max_iterations : int
        Forward-backward passes allowed to close the lap, 1 to 1000.
    """

    tolerance: float = 1e-7
    max_iterations: int = 200

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_range("tolerance", self.tolerance, "", 1e-12, 1e-2)
        if isinstance(self.max_iterations, bool) or not isinstance(self.max_iterations, (int, np.integer)) \
                or not 1 <= self.max_iterations <= 1000:
            raise ValidationError(f"max_iterations = {self.max_iterations!r}: allowed whole numbers 1 to 1000",
                                  field="max_iterations", value=self.max_iterations, allowed="1 to 1000")


@array_equality
@dataclass(frozen=True)
class Lap:
    """A quasi-steady lap (or open run); traces have shape (n,), one value per station.

    Attributes
    ----------
    setup_name : str
    track_name, line : str
        The track's name and line (``"path"`` and ``"custom"`` for :func:`solve_path`).
    options : LapOptions
    closed : bool
        True for a lap (station n is station 0), False for an open run.
    lap_time : float
        Time from the first station round to it again (closed) or to the last station. [s]
    sector_times : ndarray, shape (k,)
        Time in each sector, from the track's sector boundaries (one sector if it has none). [s]
    sector_starts : ndarray, shape (k,)
        Distance at which each sector starts. [m]
    length : float
        Closed length (n * step) or the run's length ((n - 1) * step). [m]
    step : float
        Station spacing. [m]
    distance : ndarray
        Distance of each station from the first. [m]
    time : ndarray
        Time at which each station is passed. [s]
    speed : ndarray [m/s]
    speed_ceiling : ndarray
        The lateral envelope's speed at the station's curvature (inf on a straight). [m/s]
    curvature : ndarray [1/m]
    gear : ndarray of int
        1-based.
    engine_speed : ndarray [rad/s]
    lean : ndarray
        The motorcycle's roll from the real-roll formula (thesis 2.3.1), positive towards
        positive curvature. [rad]
    long_accel : ndarray
        Over the step from this station to the next: (V_{i+1}^2 - V_i^2)/(2 ds). [m/s^2]
    lat_accel : ndarray
        V^2 kappa. [m/s^2]
    limit : ndarray of str
        From :data:`LIMITS`.
    top_speed, min_speed : float [m/s]
    iterations : int
        Forward-backward passes used.
    converged : bool
        Whether the closure met the tolerance (always True for an open run).
    """

    setup_name: str
    track_name: str
    line: str
    options: LapOptions
    closed: bool
    lap_time: float
    sector_times: np.ndarray
    sector_starts: np.ndarray
    length: float
    step: float
    distance: np.ndarray
    time: np.ndarray
    speed: np.ndarray
    speed_ceiling: np.ndarray
    curvature: np.ndarray
    gear: np.ndarray
    engine_speed: np.ndarray
    lean: np.ndarray
    long_accel: np.ndarray
    lat_accel: np.ndarray
    limit: np.ndarray
    top_speed: float
    min_speed: float
    iterations: int
    converged: bool


# ---------------------------------------------------------------- inputs

def _options(options) -> LapOptions:
    opts = LapOptions() if options is None else options
    if not isinstance(opts, LapOptions):
        raise ValidationError("options must be LapOptions", field="options")
    return opts


def _curvature(curvature, step):
    _check_range("step", step, "m", 0.05, 50.0)
    k = np.asarray(curvature, dtype=float)
    if k.ndim != 1 or k.size < 3:
        raise ValidationError("curvature must be a list of at least 3 stations", field="curvature")
    if k.size > 200_000:
        raise ValidationError(f"{k.size} stations; allowed at most 200000", field="curvature")
    if np.any(~np.isfinite(k)) or np.any(np.abs(k) > 1.0):
        raise ValidationError("curvature must be finite, within 1 1/m (radius 1 m or more)",
                              field="curvature", unit="1/m", allowed="-1 to 1 1/m")
    return k, float(step)


def _track_parts(track):
    if not isinstance(track, Track):
        raise ValidationError(f"track must be a tracks.Track, got {type(track).__name__}", field="track")
    return track.curvature, track.step


# ---------------------------------------------------------------- ceiling

def _lateral_ceiling(mc: _Machine, kappa_abs: np.ndarray) -> np.ndarray:
    """Largest V with V^2 |kappa| <= a_y,max(V) at each station (inf where kappa = 0)."""
    curved = kappa_abs > 0
    k = np.where(curved, kappa_abs, 1.0)
    a0, _ = _max_lateral(mc, np.zeros(k.shape))
    hi = np.sqrt(a0 / k)              # a_y,max falls with speed: an upper bound
    a1, _ = _max_lateral(mc, hi)
    lo = np.sqrt(np.maximum(a1, 0.0) / k)   # feasible: a_y,max(lo) >= a_y,max(hi) = lo^2 k
    for _ in range(_CEILING_STEPS):
        mid = 0.5 * (lo + hi)
        a, _ = _max_lateral(mc, mid)
        ok = mid * mid * k <= a
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return np.where(curved, lo, np.inf)


# ---------------------------------------------------------------- tables for the passes

@dataclass(frozen=True)
class _Tables:
    thrust: np.ndarray      # (rows, nv) engine thrust at v = j * _DV [N]
    thrust0: list           # row 0 of it, as floats for the scalar passes
    v_top: np.ndarray       # (rows,) top gear's rev-limit speed [m/s]
    brake: np.ndarray       # (_N_BRAKE,) braking force B at a_y = j * da [N]
    da: float               # a_y step [m/s^2]
    alpha: float
    beta: float
    gamma: float
    sw0: float
    sw1: float


def _tables(mc: _Machine, ratios: np.ndarray) -> _Tables:
    """Engine thrust against speed per row, and the braking force against a_y."""
    v_top = mc.rev_limit / ratios[:, -1]
    nv = int(math.ceil(v_top.max() / _DV)) + 3
    v = np.arange(nv) * _DV
    thrust, _ = _engine_thrust(mc, v[None, :], ratios[:, None, :])
    # The grip limit at rest (without the lean limit) bounds every a_y the passes meet.
    grip_mc = _Machine(**{**mc.__dict__, "ay_lean": math.inf})
    da = float(_max_lateral(grip_mc, np.zeros(1))[0][0]) / (_N_BRAKE - 1)
    force, _ = _both_brakes(mc, np.arange(_N_BRAKE) * da)
    alpha, beta, gamma = _traction_coefficients(mc, mc.c_rear)
    share = mc.m * (mc.p - mc.b) / mc.p
    return _Tables(thrust=thrust, thrust0=thrust[0].tolist(), v_top=v_top, brake=force, da=da,
                   alpha=alpha, beta=beta, gamma=gamma * share * share, sw0=mc.c_front * mc.p / mc.h,
                   sw1=mc.m * mc.b / (mc.p * mc.mu) * mc.p / mc.h)


# ---------------------------------------------------------------- passes (one setup, floats)

def _forward(v0, kap, ceil, ds, mc, tb, start=0, sweep=False):
    """Forward pass from station ``start`` at speed v0, each speed at most ``ceil``.

    With ``sweep`` the pass works in ``ceil`` itself and stops at the first station where
    the cap binds: from there on the old speeds are a forward-consistent chain again.
    """
    tab = tb.thrust0
    inv_dv = 1.0 / _DV
    alpha, beta, gamma, sw0, sw1 = tb.alpha, tb.beta, tb.gamma, tb.sw0, tb.sw1
    kd, res, inv_m, two_ds = mc.kd, mc.rolling, 1.0 / mc.m, 2.0 * ds
    out = ceil if sweep else [0.0] * len(kap)
    v = v0
    out[start] = v
    for i in range(start, len(kap) - 1):
        ay = v * v * kap[i]
        x = v * inv_dv
        j = int(x)
        t0 = tab[j]
        s = t0 + (tab[j + 1] - t0) * (x - j)
        q = beta - gamma * ay * ay
        lim = alpha + (q ** 0.5 if q > 0.0 else 0.0)
        if lim < s:
            s = lim
        lim = sw0 - sw1 * ay
        if lim < s:
            s = lim
        w = v * v + two_ds * (s - kd * v * v - res) * inv_m
        v = w ** 0.5 if w > 0.0 else 0.0
        c = ceil[i + 1]
        if v >= c:
            if sweep:
                break
            v = c
        out[i + 1] = v
    return out


def _backward(vf, kap, ds, mc, tb):
    btab = tb.brake.tolist()
    last = len(btab) - 1
    inv_da = 1.0 / tb.da
    kd, res, inv_m, two_ds = mc.kd, mc.rolling, 1.0 / mc.m, 2.0 * ds
    out = list(vf)
    v = out[-1]
    for i in range(len(out) - 2, -1, -1):
        u = v * v
        k = kap[i] * inv_da
        x = u * k
        j = int(x)
        b = btab[last] if j >= last else btab[j] + (btab[j + 1] - btab[j]) * (x - j)
        w = u + two_ds * (b + kd * u + res) * inv_m
        x = w * k
        j = int(x)
        b = btab[last] if j >= last else btab[j] + (btab[j + 1] - btab[j]) * (x - j)
        w = u + two_ds * (b + kd * w + res) * inv_m
        vb = w ** 0.5
        if vb < out[i]:
            out[i] = vb
            v = vb
        else:
            v = out[i]
    return out


# ---------------------------------------------------------------- passes (many setups, arrays)

def _forward_rows(v0, kap, ceil, ds, mc, tb):
    rows = v0.shape[0]
    tab = tb.thrust
    ridx = np.arange(rows)
    inv_dv = 1.0 / _DV
    kd, res, inv_m, two_ds = mc.kd, mc.rolling, 1.0 / mc.m, 2.0 * ds
    out = np.empty((len(kap), rows))
    v = v0.copy()
    out[0] = v
    for i in range(len(kap) - 1):
        vv = v * v
        ay = vv * kap[i]
        x = v * inv_dv
        j = x.astype(np.intp)
        t0 = tab[ridx, j]
        s = t0 + (tab[ridx, j + 1] - t0) * (x - j)
        q = tb.beta - tb.gamma * ay * ay
        np.minimum(s, tb.alpha + np.sqrt(np.maximum(q, 0.0)), out=s)
        np.minimum(s, tb.sw0 - tb.sw1 * ay, out=s)
        w = vv + two_ds * (s - kd * vv - res) * inv_m
        v = np.minimum(np.sqrt(np.maximum(w, 0.0)), ceil[i + 1])
        out[i + 1] = v
    return out


def _backward_rows(vf, kap, ds, mc, tb):
    btab = tb.brake
    last = btab.size - 1
    inv_da = 1.0 / tb.da
    kd, res, inv_m, two_ds = mc.kd, mc.rolling, 1.0 / mc.m, 2.0 * ds

    def force(w, k):
        x = np.minimum(w * k, last)
        j = np.minimum(x.astype(np.intp), last - 1)
        return btab[j] + (btab[j + 1] - btab[j]) * (x - j)

    out = vf.copy()
    v = out[-1]
    for i in range(out.shape[0] - 2, -1, -1):
        u = v * v
        k = kap[i] * inv_da
        w = u + two_ds * (force(u, k) + kd * u + res) * inv_m
        w = u + two_ds * (force(w, k) + kd * w + res) * inv_m
        v = np.minimum(np.sqrt(w), out[i])
        out[i] = v
    return out


# ---------------------------------------------------------------- solver

def _close(kap_r, ceil_r, ds, mc, tb, opts, closed, start_speed, end_speed):
    """Passes until the lap closes. kap_r, ceil_r: (n+1,) for a lap (station n = 0).

    ceil_r has shape (n+1,) for one setup or (n+1, rows). Once the start speed has settled, a
    last forward pass (one setup: sweeps from each hand-over only) under the backward pass's
    speeds removes the step where the backward curve hands over to the forward curve from a
    higher speed (it would accelerate faster than the drive envelope allows). Returns
    (speed, forward, backward, iterations, converged).
    """
    kap = kap_r.tolist()
    batch = ceil_r.ndim == 2
    if batch:
        v0 = ceil_r[0].copy() if start_speed is None else np.minimum(start_speed, ceil_r[0])
        forward, backward, lower = _forward_rows, _backward_rows, np.minimum
    else:
        v0 = float(ceil_r[0]) if start_speed is None else min(start_speed, float(ceil_r[0]))
        ceil_r = ceil_r.tolist()
        forward, backward, lower = _forward, _backward, min
    converged = False
    for it in range(1, (opts.max_iterations if closed else 1) + 1):
        vf = forward(v0, kap, ceil_r, ds, mc, tb)
        if closed:
            vf[-1] = lower(vf[-1], v0)
        elif end_speed is not None:
            vf[-1] = lower(vf[-1], end_speed)
        vb = backward(vf, kap, ds, mc, tb)
        new = lower(vb[0], vb[-1])
        change = np.abs(np.asarray(new) - v0) <= opts.tolerance * np.maximum(v0, 1e-9)
        if bool(np.all(change)) or not closed:
            converged = True
            break
        v0 = new
    if batch:
        final = forward(vb[0], kap, vb, ds, mc, tb)
    else:
        # Only where the backward curve hands over to the forward curve can a step be too steep.
        f, b = np.asarray(vf), np.asarray(vb)
        final = list(vb)
        for i in np.flatnonzero((b[:-1] < f[:-1]) & (b[1:] >= f[1:])).tolist():
            forward(final[i], kap, final, ds, mc, tb, start=i, sweep=True)
    return np.asarray(final), np.asarray(vf), np.asarray(vb), it, converged


def _prepare(setup, kappa, step, opts, final_ratios=None):
    mc = _machine(setup, opts)
    finals = np.array([mc.final_ratio]) if final_ratios is None else np.asarray(final_ratios, float)
    ratios = _gear_ratios_over_v(mc, finals)
    tb = _tables(mc, ratios)
    lat = _lateral_ceiling(mc, np.abs(kappa))
    return mc, ratios, tb, lat


def _segment_times(v, ds):
    with np.errstate(divide="ignore"):
        return 2.0 * ds / (v[1:] + v[:-1])


def _check_moving(v, where):
    if np.any(~np.isfinite(v)) or np.any(v[1:] + v[:-1] <= 0.0):
        raise ValidationError(f"the machine cannot cover this {where}: the speed falls to zero",
                              field="track")


def _solve(setup, kappa, step, opts, *, closed, start_speed=None, end_speed=None, sector_starts=None,
           names=("path", "custom")):
    mc, ratios, tb, lat = _prepare(setup, kappa, step, opts)
    n = kappa.size
    ceil = np.minimum(lat, tb.v_top[0])
    if closed:
        i0 = int(np.argmin(lat))
        order = np.r_[np.arange(i0, n), np.arange(0, i0), i0]
    else:
        i0 = 0
        order = np.arange(n)
    v, vf, vb, iterations, converged = _close(np.abs(kappa)[order], ceil[order], step, mc, tb, opts,
                                              closed, start_speed, end_speed)
    dt = _segment_times(v, step)
    _check_moving(v, "lap" if closed else "path")
    # Back to the path's own order: station i of the path is position (i - i0) mod n.
    pos = (np.arange(n) - i0) % n if closed else np.arange(n)
    speed = v[pos]
    braking = (speed >= vb[pos] * (1.0 - 1e-12)) & (vb[pos] < vf[pos] * (1.0 - 1e-12))
    if closed:
        seg = dt[pos]
        v_next = v[pos + 1]
    else:
        seg = np.append(dt, dt[-1] if dt.size else 0.0)
        v_next = np.append(v[1:], v[-1])
    time = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
    lap_time = float(seg.sum()) if closed else float(dt.sum())
    length = n * step if closed else (n - 1) * step
    distance = np.arange(n) * step
    long_accel = (v_next ** 2 - speed ** 2) / (2.0 * step)
    if not closed:
        long_accel[-1] = long_accel[-2]
    return _assemble(setup, opts, mc, ratios[0], tb, closed, kappa, step, distance, time, speed, braking,
                     lat, long_accel, lap_time, length, iterations, converged,
                     sector_starts, names)


def _assemble(setup, opts, mc, ratios, tb, closed, kappa, step, distance, time, speed, braking, lat,
              long_accel, lap_time, length, iterations, converged, sector_starts, names):
    ay = speed * speed * kappa
    ay_abs = np.abs(ay)
    s_eng, gear = _engine_thrust(mc, speed, ratios)
    w = np.minimum(speed, tb.v_top[0]) * ratios[gear]
    w = np.where(gear == 0, np.maximum(w, mc.launch_speed), w)
    # Drive limit at each station (power, traction, wheelie).
    s_tr = _rear_traction(mc, ay_abs)
    s_wh = _front_drive(mc, ay_abs)
    code = np.where(s_tr < s_eng, 1, 0)
    code = np.where(s_wh < np.minimum(s_eng, s_tr), 2, code)
    code = np.where(speed >= tb.v_top[0] * (1 - 1e-9), 3, code)
    if braking.any():
        code[braking] = np.where(_stoppie_binds(mc, ay_abs[braking]), 7, 6)
    _, lean_binds = _max_lateral(mc, speed)
    at_ceiling = speed >= lat * (1.0 - 1e-6)
    code = np.where(at_ceiling, np.where(lean_binds, 4, 5), code)
    phi_i = np.arctan(ay_abs / mc.g)
    lean = roll_angle(phi_i, cg_height=mc.h, section_radius=mc.section_radius) * np.sign(kappa)
    starts = np.array([0.0]) if sector_starts is None else np.asarray(sector_starts, dtype=float)
    t_at = np.interp(np.append(starts, length), np.append(distance, length) if closed else distance,
                     np.append(time, lap_time) if closed else time)
    sector_times = np.diff(t_at)
    return Lap(setup_name=setup.name, track_name=names[0], line=names[1], options=opts, closed=closed, lap_time=lap_time,
               sector_times=sector_times, sector_starts=starts, length=float(length), step=float(step),
               distance=distance, time=time, speed=speed, speed_ceiling=lat, curvature=kappa,
               gear=gear + 1, engine_speed=w, lean=lean, long_accel=long_accel, lat_accel=ay,
               limit=np.asarray(LIMITS)[code], top_speed=float(speed.max()),
               min_speed=float(speed.min()), iterations=iterations, converged=converged)


def _sector_starts(track, length, sectors):
    """Start distance of each sector (:func:`motodyn_core.tracks.sector_bounds`). [m]"""
    bounds = np.asarray(sector_bounds(track, sectors), dtype=float)
    return bounds[:-1] * (length / bounds[-1])


def lap(setup: Setup, track: Track, options: LapOptions | None = None, *, sectors: int = 3) -> Lap:
    """One closed lap of a track, quasi-steady (module docstring).

    Parameters
    ----------
    setup : Setup
    track : tracks.Track
        Closed path with uniform stations: ``curvature`` [1/m], shape (n,), and ``step`` [m];
        station n is station 0.
    options : LapOptions, optional
    sectors : int
        Number of sectors, equal distances (:func:`motodyn_core.tracks.sector_bounds`), 1 to 20. [-]

    Returns
    -------
    Lap
        ``closed=True``; ``converged`` says whether the closure met the tolerance.
    """
    opts = _options(options)
    k, step = _curvature(*_track_parts(track))
    starts = _sector_starts(track, k.size * step, sectors)
    return _solve(setup, k, step, opts, closed=True, sector_starts=starts, names=(track.name, track.line))


def solve_path(setup: Setup, curvature, step: float, *, start_speed: float, end_speed: float | None = None,
               options: LapOptions | None = None) -> Lap:
    """An open run along a path from a given speed (a straight, a corner sequence).

    Parameters
    ----------
    setup : Setup
    curvature : array_like, shape (n,)
        Curvature at uniform stations. [1/m]
    step : float
        Station spacing. [m]
    start_speed : float
        Speed at the first station (at most its ceiling). [m/s]
    end_speed : float, optional
        Speed the machine must be down to at the last station (braking before it). [m/s]
    options : LapOptions, optional

    Returns
    -------
    Lap
        ``closed=False``, one sector, ``lap_time`` the time to the last station.
    """
    opts = _options(options)
    k, step = _curvature(curvature, step)
    _check_range("start_speed", start_speed, "m/s", 0.0, 200.0)
    if end_speed is not None:
        _check_range("end_speed", end_speed, "m/s", 0.0, 200.0)
    return _solve(setup, k, step, opts, closed=False, start_speed=float(start_speed),
                  end_speed=None if end_speed is None else float(end_speed))


def lap_times_for_final_ratios(setup: Setup, track, final_ratios, options: LapOptions | None = None) -> np.ndarray:
    """Lap times of one setup with many final-drive ratios, in one batched solve.

    The passes step through the stations once for all ratios (numpy over the ratios); the
    lateral ceiling and the braking table are shared (gearing does not change them).

    Parameters
    ----------
    setup : Setup
    track : tracks.Track
        As :func:`lap`.
    final_ratios : array_like
        Rear/front sprocket ratios, 0.5 to 10, at most 2500. [-]
    options : LapOptions, optional

    Returns
    -------
    ndarray, shape of final_ratios
        Lap time. [s]
    """
    opts = _options(options)
    k, step = _curvature(*_track_parts(track))
    finals = np.asarray(final_ratios, dtype=float)
    if finals.size == 0 or finals.size > 2500 or np.any(~np.isfinite(finals)) \
            or np.any(finals < 0.5) or np.any(finals > 10.0):
        raise ValidationError("final ratios must be 1 to 2500 numbers from 0.5 to 10", field="final_ratios",
                              allowed="0.5 to 10")
    shape = finals.shape
    mc, ratios, tb, lat = _prepare(setup, k, step, opts, finals.ravel())
    n = k.size
    i0 = int(np.argmin(lat))
    order = np.r_[np.arange(i0, n), np.arange(0, i0), i0]
    ceil = np.minimum(lat[order][:, None], tb.v_top[None, :])
    v, _, _, _, _ = _close(np.abs(k)[order], ceil, step, mc, tb, opts, True, None, None)
    _check_moving(v, "lap")
    return _segment_times(v, step).sum(axis=0).reshape(shape)


def lap_times_for_sprockets(setup: Setup, track, fronts, rears, options: LapOptions | None = None) -> np.ndarray:
    """Lap time for every front x rear sprocket pair (the gearing page's grid).

    Parameters
    ----------
    setup : Setup
    track : tracks.Track
        As :func:`lap`.
    fronts, rears : array_like of int, shape (nf,) and (nr,)
        Tooth counts within the transmission's ranges (8-30 front, 20-80 rear). [teeth]
    options : LapOptions, optional

    Returns
    -------
    ndarray, shape (nf, nr)
        Lap time. [s]
    """
    f = np.asarray(fronts)
    r = np.asarray(rears)
    if f.ndim != 1 or r.ndim != 1 or f.size == 0 or r.size == 0 or f.size * r.size > 2500:
        raise ValidationError("sprocket lists must be non-empty with at most 2500 pairs", field="sprocket")
    for name, arr, lo, hi in (("front_sprocket", f, 8, 30), ("rear_sprocket", r, 20, 80)):
        if arr.dtype.kind not in "iuf" or np.any(arr < lo) or np.any(arr > hi) or np.any(np.round(arr) != arr):
            raise ValidationError(f"transmission.{name}: allowed whole numbers {lo} to {hi}",
                                  field=f"transmission.{name}", allowed=f"{lo} to {hi}")
    return lap_times_for_final_ratios(setup, track, r[None, :].astype(float) / f[:, None].astype(float),
                                      options)
