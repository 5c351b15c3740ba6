"""Sharp's 1971 motorcycle ("model 1"), linearised about straight running at constant speed.

Eight states (:data:`STATES`): lateral velocity of the rear contact, yaw rate, roll rate,
roll, steer rate, steer, and the front and rear tyres' side forces, each lagging its steady
value by a relaxation length. Input: the rider's steering torque. The equations were derived
once with Kane's method (``scripts/derive_sharp.py``); their numpy code is
:mod:`motodyn_core._sharp_generated`. Model, conventions and validation:
docs/model/motorcycle.md.

Axes (Sharp 1971, Meijaard et al. 2007): x forward, y right, z down. Positive roll leans
right, positive steer turns the front wheel right, positive yaw rate turns right, positive
lateral velocity and side forces point right, a positive steering torque turns the
handlebar right.

References: R. S. Sharp, "The stability and control of motorcycles", J. Mech. Eng. Sci.
13(5):316-329, 1971; D. J. N. Limebeer and R. S. Sharp, "Bicycles, motorcycles and
models", IEEE Control Systems Magazine 26(5):34-61, 2006; V. Cossalter, *Motorcycle
Dynamics*, ch. 6.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._results import array_equality
from . import _sharp_generated as _gen
from . import stability as stab
from .errors import ValidationError
from .setup import _num, _Params

__all__ = ["STATES", "SharpParameters", "SHARP_1971", "from_setup", "to_benchmark",
           "state_matrices", "RULES", "modes", "CriticalSpeeds", "critical_speeds",
           "SteerResponse", "steer_torque_response"]

#: State names, in the order of the rows of the state matrix.
STATES = _gen.STATES

# Sharp 1971 Appendix 3 is in British units; conversion factors to 8 significant digits.
_SLUG = 14.593903        # kg
_SLUG_FT2 = 1.3558179    # kg m^2
_FT = 0.3048             # m
_LB = 4.4482216          # N


@dataclass(frozen=True, kw_only=True)
class SharpParameters(_Params):
    """Sharp's motorcycle: two frames, two thin wheels, two linear tyres with relaxation (SI).

    Positions are at zero roll and steer, from the rear contact point (x forward) and above
    the ground. The frames' masses and inertias include their wheels except for the wheels'
    spin inertias, which are separate (the engine flywheel, geared, is in the rear's). Each
    field's range is in its metadata; :func:`from_setup` says which setup field gives it.

    Attributes
    ----------
    rear_mass, front_mass : float
        M_r (rear frame, rider, rear wheel), M_f (fork, handlebar, front wheel). [kg]
        Sharp 1971 Appendix 3: 14.9 and 2.1 slug.
    rear_roll_inertia, rear_yaw_inertia : float
        I_rx, I_rz about the rear frame's mass centre. [kg m^2] Appendix 3: 23 and 15.54 slug ft^2.
    rear_product_inertia : float
        C_rxz, the integral of x z dm about that centre, x forward, z down. [kg m^2]
        Appendix 3: 1.28 slug ft^2.
    front_roll_inertia, front_yaw_inertia : float
        I_fx, I_fz about the front frame's mass centre, perpendicular to and along the
        steering axis. [kg m^2] Appendix 3: 0.91 and 0.326 slug ft^2.
    rear_cg_x, rear_cg_height : float
        b, h of the rear frame's mass centre. [m] Appendix 3: 1.574, 2.02 ft.
    front_cg_x, front_cg_height : float
        The front frame's mass centre. [m] From Appendix 3's Z_f = 226 lb and e = 0.08 ft
        (docs/model/motorcycle.md, "Parameters").
    wheelbase, trail : float
        w (Cossalter p. 262 and the thesis's Table 9: 1.414 m), t (0.38 ft). [m]
    caster : float
        epsilon, steering axis from the vertical, top backwards. [rad] Appendix 3: 0.4715.
    front_wheel_radius, rear_wheel_radius : float
        R_f, R_r. [m] Appendix 3: 1 ft.
    front_wheel_inertia, rear_wheel_inertia : float
        Spin inertias i_fy, i_ry (the rear's with the geared flywheel). [kg m^2]
        Appendix 3: 0.53, 0.775 slug ft^2.
    front_cornering_stiffness, front_camber_stiffness : float
        C_f1, C_f2. [N/rad] Appendix 3: 2512, 211 lb/rad.
    rear_cornering_stiffness, rear_camber_stiffness : float
        C_r1, C_r2. [N/rad] Appendix 3: 3559, 298 lb/rad.
    front_relaxation_length, rear_relaxation_length : float
        sigma_f, sigma_r. [m] Appendix 3: 0.8 ft.
    steering_damping : float
        K. [N m s/rad] Appendix 3: 5 lb ft s/rad.
    gravity : float
        g. [m/s^2] 9.81 (32.2 ft/s^2).
    """

    _section = "sharp"
    rear_mass: float = _num("kg", 1.0, 2000.0, "Rear frame mass with rider and rear wheel, M_r")
    front_mass: float = _num("kg", 0.1, 200.0, "Front frame mass (steering assembly, front wheel)")
    rear_roll_inertia: float = _num("kg*m^2", 0.0, 500.0, "Rear frame roll inertia I_rx",
                                    lo_open=True)
    rear_yaw_inertia: float = _num("kg*m^2", 0.0, 500.0, "Rear frame yaw inertia I_rz",
                                   lo_open=True)
    rear_product_inertia: float = _num("kg*m^2", -100.0, 100.0, "Rear frame product of inertia "
                                       "C_rxz, integral of x z dm (x forward, z down)")
    front_roll_inertia: float = _num("kg*m^2", 0.0, 50.0, "Front frame inertia I_fx about an "
                                     "axis perpendicular to the steering axis")
    front_yaw_inertia: float = _num("kg*m^2", 0.0, 50.0, "Front frame inertia I_fz about an "
                                    "axis parallel to the steering axis", lo_open=True)
    rear_cg_x: float = _num("m", 0.0, 3.0, "Rear frame centre ahead of the rear contact, b",
                            lo_open=True)
    rear_cg_height: float = _num("m", 0.0, 2.0, "Rear frame centre height, h", lo_open=True)
    front_cg_x: float = _num("m", 0.0, 3.5, "Front frame centre ahead of the rear contact",
                             lo_open=True)
    front_cg_height: float = _num("m", 0.0, 2.0, "Front frame centre height", lo_open=True)
    wheelbase: float = _num("m", 0.5, 3.0, "Wheelbase w (contact to contact)")
    trail: float = _num("m", -0.3, 0.5, "Trail t (front contact behind the axis's foot)")
    caster: float = _num("rad", -math.radians(10.0), math.radians(60.0),
                         "Caster epsilon (steering axis from the vertical, top backwards)")
    front_wheel_radius: float = _num("m", 0.1, 1.0, "Front wheel radius R_f")
    rear_wheel_radius: float = _num("m", 0.1, 1.0, "Rear wheel radius R_r")
    front_wheel_inertia: float = _num("kg*m^2", 0.0, 10.0, "Front wheel spin inertia i_fy")
    rear_wheel_inertia: float = _num("kg*m^2", 0.0, 20.0, "Rear wheel spin inertia i_ry with "
                                     "the geared engine flywheel")
    front_cornering_stiffness: float = _num("N/rad", 0.0, 1.0e12, "Front cornering stiffness C_f1",
                                            lo_open=True)
    front_camber_stiffness: float = _num("N/rad", 0.0, 1.0e12, "Front camber stiffness C_f2")
    rear_cornering_stiffness: float = _num("N/rad", 0.0, 1.0e12, "Rear cornering stiffness C_r1",
                                           lo_open=True)
    rear_camber_stiffness: float = _num("N/rad", 0.0, 1.0e12, "Rear camber stiffness C_r2")
    front_relaxation_length: float = _num("m", 0.0, 2.0, "Front tyre relaxation length sigma_f",
                                          lo_open=True)
    rear_relaxation_length: float = _num("m", 0.0, 2.0, "Rear tyre relaxation length sigma_r",
                                         lo_open=True)
    steering_damping: float = _num("N*m*s/rad", 0.0, 1000.0, "Steering damper K")
    gravity: float = _num("m/s^2", 0.0, 30.0, "Gravitational acceleration g", lo_open=True)

    def _check(self) -> None:
        for name in ("rear_cg_x", "front_cg_x"):
            x = getattr(self, name)
            if x >= self.wheelbase + self.trail + 0.5:
                self._fail(name, x, "m", f"(0, {self.wheelbase + self.trail + 0.5:g}) m",
                           "the mass centre must lie within the machine")

    @property
    def front_load(self) -> float:
        """Static front tyre load, g (M_r b + M_f x_f) / w. [N]"""
        return self.gravity * (self.rear_mass * self.rear_cg_x
                               + self.front_mass * self.front_cg_x) / self.wheelbase


def _front_centre_from_load(load: float, offset: float) -> tuple[float, float]:
    """Front frame mass centre from Sharp's static front load Z_f and offset e (British units).

    Sharp's a and f (one transcription only) place the centre nowhere that reproduces
    Z_f = 226 lb, so the centre is put where the moment balance about the rear contact puts it,
    e ahead of the steering axis (docs/model/motorcycle.md, "Parameters").
    """
    g, w, t, eps = 32.174, 1.414 / _FT, 0.38, 0.4715
    x = (load * w - 14.9 * g * 1.574) / (2.1 * g)
    s = (w + t + offset * math.cos(eps) - x) / math.sin(eps)   # along the axis from its foot
    return x * _FT, (s * math.cos(eps) + offset * math.sin(eps)) * _FT


_XF, _HF = _front_centre_from_load(226.0, 0.08)

#: Sharp's standard machine (Sharp 1971, Appendix 3), British units converted to SI. The
#: wheelbase (not in the appendix's transcription) is Cossalter's and the thesis's 1.414 m.
SHARP_1971 = SharpParameters(
    rear_mass=14.9 * _SLUG, front_mass=2.1 * _SLUG,
    rear_roll_inertia=23.0 * _SLUG_FT2, rear_yaw_inertia=15.54 * _SLUG_FT2,
    rear_product_inertia=1.28 * _SLUG_FT2,
    front_roll_inertia=0.91 * _SLUG_FT2, front_yaw_inertia=0.326 * _SLUG_FT2,
    rear_cg_x=1.574 * _FT, rear_cg_height=2.02 * _FT, front_cg_x=_XF, front_cg_height=_HF,
    wheelbase=1.414, trail=0.38 * _FT, caster=0.4715,
    front_wheel_radius=1.0 * _FT, rear_wheel_radius=1.0 * _FT,
    front_wheel_inertia=0.53 * _SLUG_FT2, rear_wheel_inertia=0.775 * _SLUG_FT2,
    front_cornering_stiffness=2512.0 * _LB, front_camber_stiffness=211.0 * _LB,
    rear_cornering_stiffness=3559.0 * _LB, rear_camber_stiffness=298.0 * _LB,
    front_relaxation_length=0.8 * _FT, rear_relaxation_length=0.8 * _FT,
    steering_damping=5.0 * _LB * _FT, gravity=9.81,
)


def from_setup(setup) -> SharpParameters:
    """Sharp's parameters of a motodyn setup (docs/model/motorcycle.md, "Parameters").

    Parameters
    ----------
    setup : motodyn_core.setup.Setup
        The machine: ``chassis`` holds Sharp's bodies and tyres (thesis Table 9 is Sharp's
        standard machine), ``vehicle`` the wheelbase and gravity, ``tyres`` the size codes
        that give the wheel radii.

    Returns
    -------
    SharpParameters
        The front frame's centre is :func:`motodyn_core.machine.front_frame_centre` at zero
        steer (on the steering axis at height h_f, e ahead of it); the wheel radii are
        :func:`motodyn_core.machine.mass_properties`'s (tyre codes).
    """
    from .machine import front_frame_centre, mass_properties

    c, v = setup.chassis, setup.vehicle
    mp = mass_properties(setup)
    xf, _, zf = front_frame_centre(c, v.wheelbase, 0.0)
    return SharpParameters(
        rear_mass=c.rear_mass, front_mass=c.front_mass,
        rear_roll_inertia=c.rear_roll_inertia, rear_yaw_inertia=c.rear_yaw_inertia,
        rear_product_inertia=c.rear_product_inertia,
        front_roll_inertia=c.front_roll_inertia, front_yaw_inertia=c.front_yaw_inertia,
        rear_cg_x=c.rear_cg_from_rear, rear_cg_height=c.rear_cg_height,
        front_cg_x=xf, front_cg_height=zf,
        wheelbase=v.wheelbase, trail=c.trail, caster=c.caster,
        front_wheel_radius=mp.front_wheel_radius, rear_wheel_radius=mp.rear_wheel_radius,
        front_wheel_inertia=c.front_wheel_inertia, rear_wheel_inertia=c.rear_wheel_inertia,
        front_cornering_stiffness=c.front_cornering_stiffness,
        front_camber_stiffness=c.front_camber_stiffness,
        rear_cornering_stiffness=c.rear_cornering_stiffness,
        rear_camber_stiffness=c.rear_camber_stiffness,
        front_relaxation_length=c.front_relaxation_length,
        rear_relaxation_length=c.rear_relaxation_length,
        steering_damping=c.steering_damping, gravity=v.gravity,
    )


def to_benchmark(params: SharpParameters):
    """The Whipple-Carvallo bicycle of the same machine: Sharp's with laterally rigid tyres.

    Parameters
    ----------
    params : SharpParameters
        The machine.

    Returns
    -------
    motodyn_core.whipple.BenchmarkParameters
        Massless thin wheels with Sharp's spin inertias i and diametral inertias i/2 (an
        axisymmetric thin disc), taken out of the frames' roll and yaw inertias, which
        include them in Sharp's data; the front frame (fork, handlebar, front wheel's mass)
        becomes the benchmark's H, its inertias I_fx, I_fz turned by the caster into the
        rear frame's axes. Pitch inertias, which no linear equation holds, are set to the
        larger of the other two. The product of inertia changes sign (Sharp's is the
        integral of x z dm, the benchmark's the tensor entry).
    """
    from .whipple import BenchmarkParameters

    p = params
    se, ce = math.sin(p.caster), math.cos(p.caster)
    ir, jf = p.rear_wheel_inertia / 2.0, p.front_wheel_inertia / 2.0
    bxx, bzz = p.rear_roll_inertia - ir, p.rear_yaw_inertia - ir
    fx, fz = p.front_roll_inertia - jf, p.front_yaw_inertia - jf
    return BenchmarkParameters(
        w=p.wheelbase, c=p.trail, lam=p.caster, g=p.gravity,
        rR=p.rear_wheel_radius, mR=0.0, IRxx=ir, IRyy=p.rear_wheel_inertia,
        xB=p.rear_cg_x, zB=-p.rear_cg_height, mB=p.rear_mass,
        IBxx=bxx, IByy=max(bxx, bzz), IBzz=bzz, IBxz=-p.rear_product_inertia,
        xH=p.front_cg_x, zH=-p.front_cg_height, mH=p.front_mass,
        IHxx=fx * ce ** 2 + fz * se ** 2, IHyy=max(fx, fz), IHzz=fx * se ** 2 + fz * ce ** 2,
        IHxz=(fz - fx) * se * ce,
        rF=p.front_wheel_radius, mF=0.0, IFxx=jf, IFyy=p.front_wheel_inertia)


def _speeds(speed) -> tuple[np.ndarray, bool]:
    u = np.asarray(speed, dtype=float)
    scalar = u.ndim == 0
    u = np.atleast_1d(u)
    if u.ndim != 1:
        raise ValidationError(f"speed must be a scalar or a 1-D array, got shape {u.shape}",
                              field="speed", value=u.shape, unit="m/s",
                              allowed="a scalar or 1-D array")
    bad = ~np.isfinite(u) | (u <= 0)
    if bad.any():
        x = float(u[np.flatnonzero(bad)[0]])
        raise ValidationError(
            f"speed = {x!r} m/s is out of range: allowed (0, inf) m/s, finite (the tyres' "
            "relaxation lag divides by the speed)", field="speed", value=x, unit="m/s",
            allowed="(0, inf) m/s, finite")
    return u, scalar


def state_matrices(params: SharpParameters, speed) -> tuple[np.ndarray, np.ndarray]:
    """State-space matrices of Sharp's motorcycle at each speed: dx/dt = A x + B T.

    Parameters
    ----------
    params : SharpParameters
        The machine.
    speed : float or array_like
        Forward speed u, 1-D array or scalar, each finite and above 0. [m/s]

    Returns
    -------
    A : ndarray, shape (n, 8, 8), or (8, 8) for a scalar speed
        State matrix; rows and columns in the order of :data:`STATES`. [SI: 1/s, and the
        ratios of the states' units]
    B : ndarray, shape (n, 8, 1), or (8, 1) for a scalar speed
        Input matrix for the steering torque T. [state unit / (s N m)]

    Notes
    -----
    E dx/dt = F(u) x + G T from Kane's method (docs/model/motorcycle.md); E and G do not
    depend on the speed, so A = E^-1 F(u) and B = E^-1 G take one 8x8 inverse for all speeds.
    """
    if not isinstance(params, SharpParameters):
        raise ValidationError(f"params must be SharpParameters, got {type(params).__name__}",
                              field="params", value=params)
    u, scalar = _speeds(speed)
    E, F, G = _gen.descriptor(params, u)
    e_inv = np.linalg.inv(E)
    A = np.matmul(e_inv, F)
    B = np.broadcast_to(e_inv @ G, (u.size, 8, 1)).copy()
    if scalar:
        return A[0], B[0]
    return A, B


# ------------------------------------------------------------------------------------ modes

#: Mode rules (docs/model/motorcycle.md, "Modes"): wobble is the steer-dominated oscillation
#: of 4-20 Hz; weave the slowest oscillation below 5 Hz (its two real parents where it has none);
#: capsize the slowest real root. What is left is "other 1", "other 2", ... by modulus: the
#: fast real steer root, and the tyres' lateral mode (about 6.6 Hz at low speed, two real
#: roots above about 18 m/s for Sharp's machine).
RULES = stab.ModeRules(
    coordinates=(stab.Coordinate(name="roll", index=3),
                 stab.Coordinate(name="steer", index=5),
                 stab.Coordinate(name="yaw", index=1, rate=True),
                 stab.Coordinate(name="lateral", index=0, rate=True, scale=1.4, unit="m")),
    rules=(stab.ModeRule(name="wobble", oscillatory=True, band_hz=(4.0, 20.0), dominant=("steer",),
                         prefer="steer"),
           stab.ModeRule(name="weave", oscillatory=True, band_hz=(0.0, 5.0), prefer="slowest",
                         real_pair="least stable"),
           stab.ModeRule(name="capsize", oscillatory=False, prefer="slowest")))


def modes(params: SharpParameters, speeds) -> stab.Modes:
    """Eigenvalues, eigenvectors and labelled modes at every speed, in one vectorized call.

    Parameters
    ----------
    params : SharpParameters
        The machine.
    speeds : array_like, shape (n,)
        Forward speeds, each finite and above 0. [m/s]

    Returns
    -------
    stability.Modes
        Labels "wobble", "weave", "capsize" and "other i" (:data:`RULES`).
    """
    u, _ = _speeds(speeds)
    return stab.compute_modes(u, state_matrices(params, u)[0], RULES)


@dataclass(frozen=True)
class CriticalSpeeds:
    """Critical speeds of the motorcycle in the searched range; None where none.

    Attributes
    ----------
    weave : float or None
        Lowest speed where the weave becomes stable. [m/s]
    capsize : float or None
        Lowest speed where the capsize root becomes unstable. [m/s]
    wobble : float or None
        Lowest speed where the wobble becomes unstable. [m/s]
    """

    weave: float | None
    capsize: float | None
    wobble: float | None


def critical_speeds(params: SharpParameters, speed_min: float = 0.5, speed_max: float = 100.0, *,
                    grid: int = 400) -> CriticalSpeeds:
    """Weave, capsize and wobble speeds in [speed_min, speed_max] by bracketing and Brent's method.

    Parameters
    ----------
    params : SharpParameters
        The machine.
    speed_min, speed_max : float
        The speed range searched, 0 < speed_min < speed_max <= 1000. [m/s]
    grid : int
        Bracketing intervals (10 to 1e5). [-]

    Returns
    -------
    CriticalSpeeds
    """
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or not 10 <= grid <= 10**5:
        raise ValidationError(f"grid = {grid!r} is out of range: allowed 10 to 1e5 intervals",
                              field="grid", value=grid, allowed="integer in [10, 1e5]")
    lo, hi = speed_min, speed_max
    for name, x, top in (("speed_min", lo, 1000.0), ("speed_max", hi, 1000.0)):
        ok = isinstance(x, (int, float, np.floating)) and not isinstance(x, bool)
        if not ok or not (math.isfinite(x) and 0 < x <= top) or (name == "speed_max" and x <= lo):
            allowed = f"({lo:g}, 1000] m/s" if name == "speed_max" and ok else "(0, 1000] m/s"
            raise ValidationError(f"{name} = {x!r} m/s is out of range: allowed {allowed}",
                                  field=name, value=x, unit="m/s", allowed=allowed)
    speeds = np.linspace(float(lo), float(hi), grid + 1)

    def a_of(u):
        return state_matrices(params, u)[0]

    return CriticalSpeeds(
        weave=stab.critical_speed(a_of, RULES, "weave", speeds, becomes="stable", xtol=1e-10),
        capsize=stab.critical_speed(a_of, RULES, "capsize", speeds, becomes="unstable", xtol=1e-10),
        wobble=stab.critical_speed(a_of, RULES, "wobble", speeds, becomes="unstable", xtol=1e-10))


# -------------------------------------------------------------------------------- response

@array_equality
@dataclass(frozen=True)
class SteerResponse:
    """Response of the motorcycle to a steering-torque history at constant speed.

    Attributes
    ----------
    speed : float
        [m/s]
    time : ndarray, shape (N,)
        [s]
    steer_torque : ndarray, shape (N,)
        T, held from each sample to the next; positive turns the handlebar right. [N m]
    states : ndarray, shape (N, 8)
        The model's states in the order of :data:`STATES`. [SI]
    roll, steer : ndarray, shape (N,)
        phi, delta (positive right). [rad]
    yaw : ndarray, shape (N,)
        Heading psi of the rear frame (positive right). [rad]
    yaw_rate : ndarray, shape (N,)
        [rad/s]
    lateral_velocity : ndarray, shape (N,)
        Of the rear contact, along the rear frame's y axis. [m/s]
    x, y : ndarray, shape (N,)
        Rear contact point on the road: x = u t forward, y' = u psi + v to the right (linear). [m]
    """

    speed: float
    time: np.ndarray
    steer_torque: np.ndarray
    states: np.ndarray
    roll: np.ndarray
    steer: np.ndarray
    yaw: np.ndarray
    yaw_rate: np.ndarray
    lateral_velocity: np.ndarray
    x: np.ndarray
    y: np.ndarray


def steer_torque_response(params: SharpParameters, speed: float, steer_torque,
                          time) -> SteerResponse:
    """Exact linear response to a steering torque held between samples, from straight running.

    Parameters
    ----------
    params : SharpParameters
        The machine.
    speed : float
        Forward speed, above 0. [m/s]
    steer_torque : array_like, shape (N,)
        T at each sample (build with :func:`motodyn_core.stability.pulse`, ``step``,
        ``doublet``). [N m]
    time : array_like, shape (N,)
        Uniform sample times. [s]

    Returns
    -------
    SteerResponse

    Notes
    -----
    The eight states are extended with the heading psi' = r and the lateral position of the
    rear contact y' = u psi + v, and integrated exactly (zero-order hold) by
    :func:`motodyn_core.stability.response`.
    """
    u, scalar = _speeds(speed)
    if not scalar:
        raise ValidationError("speed must be a single number for a time response", field="speed",
                              value=np.shape(speed), unit="m/s", allowed="a scalar in (0, inf) m/s")
    us = float(u[0])
    a8, b8 = state_matrices(params, us)
    a = np.zeros((10, 10))
    a[:8, :8] = a8
    a[8, 1] = 1.0
    a[9, 0], a[9, 8] = 1.0, us
    b = np.zeros((10, 1))
    b[:8] = b8
    r = stab.response(a, b, steer_torque, time)
    x = r.states
    return SteerResponse(us, r.time, r.inputs[:, 0], x[:, :8], x[:, 3], x[:, 5], x[:, 8], x[:, 1],
                         x[:, 0], us * r.time, x[:, 9])
