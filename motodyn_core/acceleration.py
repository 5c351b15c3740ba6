"""What both rectilinear models share: options, results, figures, loads and the road load.

The two models (docs/model/rectilinear.md) live in :mod:`motodyn_core.acceleration_published`
(the thesis's Simulink model as printed) and :mod:`motodyn_core.acceleration_corrected` (the
launch model with clutch, limits and shifts); :mod:`motodyn_core.rectilinear` is the one entry
point to both. Each model reads its machine from :func:`motodyn_core.machine.rectilinear_body`:
the thesis's Table 5 values (published) or the consistent machine (corrected).

The functions here that are not in ``__all__`` (loads, root search, time grid, refusals) are
shared by the two model modules and are not part of the public API.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._results import array_equality
from .errors import ValidationError
from .machine import RigidBody, rectilinear_body
from .setup import Engine, Setup, Vehicle
from .units import EIGHTH_MILE, KMH, QUARTER_MILE, RPM

__all__ = ["AccelerationOptions", "AccelerationRun", "Metrics", "LIMITS", "VARIANTS",
           "compute_metrics", "traction_threshold", "wheelie_threshold", "road_load"]

VARIANTS = ("published", "corrected")

#: What governs the acceleration at an instant, as stored in ``AccelerationRun.limit``.
LIMITS = ("power", "clutch", "traction", "wheelie", "rev_limiter", "shifting", "drag_equilibrium")

#: Thesis Table 4 splits the rolling resistance as 0.01 N_r + 0.01 N_f in the moment balance.
TABLE4_ROLLING = 0.01
#: |a| below this is reported as drag equilibrium. [m/s^2]
EQUILIBRIUM_ACCEL = 0.05


def check_variant(variant) -> None:
    """Raise unless ``variant`` is one of :data:`VARIANTS`."""
    if variant not in VARIANTS:
        raise ValidationError(f"variant = {variant!r}: allowed {', '.join(VARIANTS)}",
                              field="variant", value=variant, allowed=", ".join(VARIANTS))


def body_of(setup: Setup, variant: str) -> RigidBody:
    """The machine ``variant`` sees (:func:`motodyn_core.machine.rectilinear_body`), variant checked."""
    check_variant(variant)
    return rectilinear_body(setup, variant)


def road_load(vehicle: Vehicle, mass: float, speed):
    """Aerodynamic drag plus rolling resistance, 1/2 rho C_D A V^2 + f_w m g (thesis 1.2.1). [N]

    Parameters
    ----------
    vehicle : Vehicle
        Air density, drag area, rolling coefficient and gravity.
    mass : float
        Machine with rider. [kg]
    speed : array_like
        Road speed. [m/s]

    Returns
    -------
    float or ndarray
        The resistance, of speed's shape. [N]
    """
    v = np.asarray(speed, dtype=float)
    r = (0.5 * vehicle.air_density * vehicle.drag_area * v ** 2
         + vehicle.rolling_coefficient * mass * vehicle.gravity)
    return float(r) if r.ndim == 0 else r


def load_rolling(vehicle: Vehicle, consistent_loads: bool) -> float:
    """f of the front-load formula: f_w (consistent with the motion equation) or Table 4's 0.01."""
    return vehicle.rolling_coefficient if consistent_loads else TABLE4_ROLLING


def front_load(vehicle: Vehicle, body, thrust, f: float):
    """N_f = m g (b + f h)/p - S h/p (thesis Table 4, b from the rear contact). [N]; negative: a wheelie.

    ``body`` is anything with ``mass``, ``cg_from_rear`` and ``cg_height`` (a RigidBody).
    """
    mg = body.mass * vehicle.gravity
    return mg * (body.cg_from_rear + f * body.cg_height) / vehicle.wheelbase \
        - np.asarray(thrust) * body.cg_height / vehicle.wheelbase


def wheelie_force(vehicle: Vehicle, body: RigidBody, f: float) -> float:
    """Thrust at which N_f of :func:`front_load` reaches zero, m g (b + f h)/h. [N]"""
    return body.mass * vehicle.gravity * (body.cg_from_rear + f * body.cg_height) / body.cg_height


def traction_force(vehicle: Vehicle, body: RigidBody, mu: float, f: float) -> float:
    """Largest thrust the rear tyre transmits, mu times a rear load that never exceeds the weight. [N]

    Below the wheelie threshold N_r = m g (p - b - f h)/p + S h/p, so S = mu N_r gives
    S_lin = mu m g (p - b - f h)/p / (1 - mu h/p) (infinite for mu h/p >= 1); above it the front
    wheel is off the ground and N_r = m g. S = mu min(N_r(S), m g) has the one solution
    min(S_lin, mu m g) (docs/model/rectilinear.md 3.2).
    """
    p, b, h = vehicle.wheelbase, body.cg_from_rear, body.cg_height
    mg = body.mass * vehicle.gravity
    if mu * h / p >= 1.0:
        return mu * mg
    return min(mu * mg * (p - b - f * h) / p / (1.0 - mu * h / p), mu * mg)


def wheelie_threshold(setup: Setup, *, consistent_loads: bool = True, variant: str = "corrected") -> float:
    """Thrust above which the front load of Table 4 turns negative. [N]

    Parameters
    ----------
    setup : Setup
    consistent_loads : bool, default True
        f = f_w, the motion equation's rolling coefficient; False: Table 4's 0.01.
    variant : str, default "corrected"
        The consistent machine (``"corrected"``) or Table 5's (``"published"``).

    Returns
    -------
    float
        S_w = m g (b + f h) / h (thesis Table 4 with N_f = 0). [N]
    """
    body = body_of(setup, variant)
    return wheelie_force(setup.vehicle, body, load_rolling(setup.vehicle, consistent_loads))


def traction_threshold(setup: Setup, friction_coefficient: float, *, consistent_loads: bool = True,
                       variant: str = "corrected") -> float:
    """Largest thrust the rear tyre transmits, S = mu N_r, the rear load at most the weight. [N]

    Parameters
    ----------
    setup : Setup
    friction_coefficient : float
        Tyre-road friction coefficient mu. [-]
    consistent_loads : bool, default True
        As in :func:`wheelie_threshold`.
    variant : str, default "corrected"
        As in :func:`wheelie_threshold`.

    Returns
    -------
    float
        min(mu m g (p - b - f h)/p / (1 - mu h/p), mu m g): the first while the front wheel is on
        the ground, mu m g once it would lift (docs/model/rectilinear.md 3.2). [N]
    """
    body = body_of(setup, variant)
    return traction_force(setup.vehicle, body, friction_coefficient,
                          load_rolling(setup.vehicle, consistent_loads))


@dataclass(frozen=True, kw_only=True)
class AccelerationOptions:
    """Switches and parameters of the corrected launch model (docs/model/rectilinear.md 3).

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


@array_equality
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
    front_load : ndarray
        Vertical load on the front wheel, N_f of Table 4; negative: a wheelie (reported by the
        published model, and by the corrected one with its wheelie limit off). [N]
    rear_load : ndarray
        Vertical load on the rear wheel: m g - N_f (published, as printed: above the weight in
        a wheelie); m g - max(N_f, 0) (corrected: never above the weight). [N]
    gear : ndarray of int
    engine_speed : ndarray [rad/s]
    limit : ndarray of str
        What governs the acceleration, one of :data:`LIMITS`.
    top_speed : float
        Speed the last gear reached tends to: its first drag equilibrium, or its rev-limited
        speed; the run never exceeds it. [m/s]
    top_speed_gear : int
    top_speed_engine_speed : float [rad/s]
    top_speed_limit : str
        ``"drag_equilibrium"`` or ``"rev_limiter"``.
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


def time_grid(duration: float, time_step: float) -> np.ndarray:
    """The output times 0, dt, ..., duration. [s]"""
    n = int(round(duration / time_step))
    return np.arange(n + 1) * time_step


def check_gear(setup: Setup, gear) -> None:
    """Raise unless ``gear`` is one of the setup's gears (1-based)."""
    n = len(setup.transmission.gears)
    if isinstance(gear, bool) or not isinstance(gear, (int, np.integer)) or not 1 <= gear <= n:
        raise ValidationError(f"gear = {gear!r} does not exist: allowed 1 to {n}", field="gear",
                              value=gear, allowed=f"1 to {n}")


def first_root(accel, v_lo, v_hi, nodes=None, n_scan=256):
    """First speed in [v_lo, v_hi] where the acceleration reaches zero, per row.

    ``accel`` maps speeds of shape (rows, n) to accelerations of that shape. ``nodes`` (rows, k)
    are the speeds where the force law changes formula (power breakpoints, clutch engagement);
    between two of them V a(V) is concave in both models (docs/model/rectilinear.md 2.3), so a
    sign change cannot hide between grid points once the nodes are on the grid, and the
    bisection in the first bracket finds the first root. Returns (root, found); rows without a
    sign change return v_hi, False.
    """
    v_lo, v_hi = np.asarray(v_lo, dtype=float), np.asarray(v_hi, dtype=float)
    grid = v_lo[:, None] + (v_hi - v_lo)[:, None] * np.linspace(0.0, 1.0, n_scan)
    if nodes is not None:
        inside = np.clip(nodes, v_lo[:, None], v_hi[:, None])
        grid = np.sort(np.concatenate([grid, inside], axis=1), axis=1)
    a = accel(grid)
    nonpos = a <= 0.0
    found = nonpos.any(axis=1)
    j = np.where(found, np.argmax(nonpos, axis=1), grid.shape[1] - 1)
    rows = np.arange(len(j))
    lo = grid[rows, np.maximum(j - 1, 0)]
    hi = grid[rows, j]
    for _ in range(60):
        if np.all(hi - lo <= 2.0 * np.finfo(float).eps * np.abs(hi)):
            break   # brackets at the resolution of a float
        mid = 0.5 * (lo + hi)
        pos = accel(mid[:, None])[:, 0] > 0.0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    return np.where(found, hi, v_hi), found


def curve_end_error(engine: Engine, gear: int, variant: str) -> ValidationError:
    """The refusal to run an engine above the last breakpoint of a curve whose last piece does not fall."""
    last = engine.speeds[-1]
    return ValidationError(
        f"engine.powers: the {variant} model would run gear {gear} above the power curve's last "
        f"breakpoint ({last / RPM:.0f} rpm) with no drag equilibrium below it, and the curve's last "
        "piece does not fall, so continuing it (thesis 1.3) gives power without bound; end the curve "
        "with a falling piece" + (" or keep the rev limiter on" if variant == "corrected" else ""),
        field="engine.powers", value=list(engine.powers), unit="W",
        allowed="a last piece that falls, or a drag equilibrium below the last breakpoint")


def cumtrapz(y, t):
    """Running trapezoidal integral of y over t along the last axis, starting at 0."""
    d = 0.5 * (y[..., 1:] + y[..., :-1]) * np.diff(t)
    return np.concatenate([np.zeros(y.shape[:-1] + (1,)), np.cumsum(d, axis=-1)], axis=-1)


def first_crossing(t, y, level):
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
    """Standard figures from a run's own time series (so the two always agree).

    Parameters
    ----------
    run : AccelerationRun

    Returns
    -------
    Metrics
        Times by linear interpolation between output samples, distance by the trapezoidal rule.
    """
    t, v = run.time, run.speed
    x = cumtrapz(v, t)

    def when(y, level):
        val = float(first_crossing(t, y, level)[0])
        return None if math.isnan(val) else val

    def speed_at(time):
        return None if time is None else float(np.interp(time, t, v))

    t8, t4 = when(x, EIGHTH_MILE), when(x, QUARTER_MILE)
    dt = np.diff(t, append=t[-1])
    wheelie = float(np.sum(dt[run.front_load <= 1e-6 * run.rear_load.max()]))
    return Metrics(top_speed=run.top_speed, top_speed_gear=run.top_speed_gear,
                   top_speed_engine_speed=run.top_speed_engine_speed,
                   top_speed_limit=run.top_speed_limit, max_speed=float(v.max()),
                   time_0_100=when(v, 100 * KMH), time_0_200=when(v, 200 * KMH),
                   time_eighth_mile=t8, trap_speed_eighth_mile=speed_at(t8),
                   time_quarter_mile=t4, trap_speed_quarter_mile=speed_at(t4),
                   wheelie_time=wheelie)
