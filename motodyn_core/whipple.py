"""The Whipple-Carvallo benchmark bicycle, linearised (Meijaard et al. 2007).

J. P. Meijaard, J. M. Papadopoulos, A. Ruina and A. L. Schwab, "Linearized dynamics equations
for the balance and steer of a bicycle: a benchmark and review", Proc. R. Soc. A 463:1955-1982
(2007), doi:10.1098/rspa.2007.1857; tables and sections cited below are the paper's.

Four rigid bodies (rear wheel R, rear frame B with rider, front frame H, front wheel F), knife-
edge wheels rolling without slip, constant forward speed v. The linearised equations of motion:

    M q'' + v C1 q' + (g K0 + v^2 K2) q = f,    q = [phi, delta],  f = [T_phi, T_delta]

phi is the rear frame's roll, delta the steer; axes x forward, y right, z down (so the mass
centres have negative z), positive roll and steer to the right. The states are
[phi, delta, phi_dot, delta_dot]; the inputs [T_phi, T_delta] (a roll torque on the rear frame
and the rider's steer torque). The canonical matrices are built from the 25 parameters with the
general formulas of the paper's Appendix A (:func:`canonical_matrices`). Model description and
the mode-labelling rules: docs/model/whipple.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from ._results import array_equality
from . import stability as stab
from .errors import ValidationError
from .setup import check_number

__all__ = ["BenchmarkParameters", "BENCHMARK", "CanonicalMatrices", "CriticalSpeeds",
           "SteadyTurn", "SteerResponse", "RULES", "canonical_matrices", "state_matrix",
           "input_matrix", "modes", "mode_shape", "critical_speeds", "steady_turn",
           "steady_turn_at_roll", "steer_torque_response"]


def _p(unit: str, lo: float, hi: float, doc: str, *, lo_open: bool = False,
       hi_open: bool = False):
    return field(metadata={"unit": unit, "lo": lo, "hi": hi, "lo_open": lo_open,
                           "hi_open": hi_open, "integer": False, "doc": doc})


_L, _MASS, _INERTIA = 10.0, 1.0e4, 1.0e4


@dataclass(frozen=True, kw_only=True)
class BenchmarkParameters:
    """The 25 parameters of the benchmark bicycle (Meijaard et al. 2007, Table 1).

    Names are the paper's. Axes: x forward, y right, z down, origin at the rear contact point;
    positions of mass centres are in the reference configuration (upright, zero steer). The
    wheels are axisymmetric: their inertia about the z axis equals that about x (IRzz = IRxx,
    IFzz = IFxx). Every field is checked against its range, and each body's inertia must be
    physical (positive semi-definite, obeying the triangle inequality).

    Attributes
    ----------
    w : float
        Wheelbase: distance between the wheel contact points. [m]
    c : float
        Trail: distance of the front contact behind the steering axis' ground point. [m]
    lam : float
        Steer axis tilt: angle of the steering axis from the vertical (pi/2 - head angle). [rad]
    g : float
        Gravitational acceleration. [m/s^2]
    rR : float
        Rear wheel radius. [m]
    mR : float
        Rear wheel mass. [kg]
    IRxx : float
        Rear wheel moment of inertia about a diameter (x, and z). [kg m^2]
    IRyy : float
        Rear wheel moment of inertia about its axle (spin). [kg m^2]
    xB : float
        Rear frame (with rider) mass centre, forward of the rear contact. [m]
    zB : float
        Rear frame mass centre, z coordinate (negative: above the ground). [m]
    mB : float
        Rear frame mass, rider included. [kg]
    IBxx : float
        Rear frame moment of inertia about x, at its mass centre. [kg m^2]
    IByy : float
        Rear frame moment of inertia about y. [kg m^2]
    IBzz : float
        Rear frame moment of inertia about z. [kg m^2]
    IBxz : float
        Rear frame product of inertia: the xz entry of its inertia tensor about its mass
        centre, -integral of x z dm (Table 1's convention). [kg m^2]
    xH : float
        Front frame (fork and handlebar) mass centre, forward of the rear contact. [m]
    zH : float
        Front frame mass centre, z coordinate. [m]
    mH : float
        Front frame mass. [kg]
    IHxx : float
        Front frame moment of inertia about x, at its mass centre. [kg m^2]
    IHyy : float
        Front frame moment of inertia about y. [kg m^2]
    IHzz : float
        Front frame moment of inertia about z. [kg m^2]
    IHxz : float
        Front frame product of inertia: the xz entry of its inertia tensor. [kg m^2]
    rF : float
        Front wheel radius. [m]
    mF : float
        Front wheel mass. [kg]
    IFxx : float
        Front wheel moment of inertia about a diameter (x, and z). [kg m^2]
    IFyy : float
        Front wheel moment of inertia about its axle (spin). [kg m^2]
    """

    w: float = _p("m", 0.0, _L, "Wheelbase", lo_open=True)
    c: float = _p("m", -2.0, 2.0, "Trail")
    lam: float = _p("rad", -math.pi / 2, math.pi / 2, "Steer axis tilt", lo_open=True,
                    hi_open=True)
    g: float = _p("m/s^2", 0.0, 100.0, "Gravitational acceleration", lo_open=True)
    rR: float = _p("m", 0.0, _L, "Rear wheel radius", lo_open=True)
    mR: float = _p("kg", 0.0, _MASS, "Rear wheel mass")
    IRxx: float = _p("kg m^2", 0.0, _INERTIA, "Rear wheel diametral inertia")
    IRyy: float = _p("kg m^2", 0.0, _INERTIA, "Rear wheel spin inertia")
    xB: float = _p("m", -_L, _L, "Rear frame mass centre x")
    zB: float = _p("m", -_L, _L, "Rear frame mass centre z")
    mB: float = _p("kg", 0.0, _MASS, "Rear frame mass", lo_open=True)
    IBxx: float = _p("kg m^2", 0.0, _INERTIA, "Rear frame inertia xx")
    IByy: float = _p("kg m^2", 0.0, _INERTIA, "Rear frame inertia yy")
    IBzz: float = _p("kg m^2", 0.0, _INERTIA, "Rear frame inertia zz")
    IBxz: float = _p("kg m^2", -_INERTIA, _INERTIA, "Rear frame product of inertia xz")
    xH: float = _p("m", -_L, _L, "Front frame mass centre x")
    zH: float = _p("m", -_L, _L, "Front frame mass centre z")
    mH: float = _p("kg", 0.0, _MASS, "Front frame mass")
    IHxx: float = _p("kg m^2", 0.0, _INERTIA, "Front frame inertia xx")
    IHyy: float = _p("kg m^2", 0.0, _INERTIA, "Front frame inertia yy")
    IHzz: float = _p("kg m^2", 0.0, _INERTIA, "Front frame inertia zz")
    IHxz: float = _p("kg m^2", -_INERTIA, _INERTIA, "Front frame product of inertia xz")
    rF: float = _p("m", 0.0, _L, "Front wheel radius", lo_open=True)
    mF: float = _p("kg", 0.0, _MASS, "Front wheel mass")
    IFxx: float = _p("kg m^2", 0.0, _INERTIA, "Front wheel diametral inertia")
    IFyy: float = _p("kg m^2", 0.0, _INERTIA, "Front wheel spin inertia")

    def __post_init__(self) -> None:
        for f in fields(self):
            v = check_number(f"bicycle.{f.name}", getattr(self, f.name), f.metadata)
            object.__setattr__(self, f.name, v)
        for body, (xx, yy, zz, xz) in {
                "R": (self.IRxx, self.IRyy, self.IRxx, 0.0),
                "B": (self.IBxx, self.IByy, self.IBzz, self.IBxz),
                "H": (self.IHxx, self.IHyy, self.IHzz, self.IHxz),
                "F": (self.IFxx, self.IFyy, self.IFxx, 0.0)}.items():
            tol = 1e-12 * max(xx, yy, zz, abs(xz), 1e-300)
            excess = {"xx": xx - yy - zz, "yy": yy - zz - xx, "zz": zz - xx - yy}
            worst = max(excess, key=excess.get)
            if excess[worst] > tol:
                name = f"I{body}{'xx' if body in 'RF' and worst == 'zz' else worst}"
            elif xx * zz - xz * xz < -tol * max(xx, zz, abs(xz)):
                name = f"I{body}xz"
            else:
                continue
            raise ValidationError(
                f"bicycle.{name}: the inertia of body {body} (xx {xx:g}, yy {yy:g}, zz {zz:g}, "
                f"xz {xz:g} kg m^2) is not physical; allowed: positive semi-definite with each "
                "principal moment at most the sum of the other two",
                field=f"bicycle.{name}", value=getattr(self, name), unit="kg m^2",
                allowed="a physical inertia tensor")
        m = canonical_matrices(self).M
        if not (m[0, 0] > 0 and np.linalg.det(m) > 1e-12 * m[0, 0] * max(m[1, 1], 1e-300)):
            raise ValidationError(
                "bicycle: the mass matrix M is singular (the front assembly has no inertia "
                "about the steering axis); allowed: a positive definite M",
                field="bicycle.IHzz", value=self.IHzz, unit="kg m^2",
                allowed="parameters giving a positive definite mass matrix")


@array_equality
@dataclass(frozen=True)
class CanonicalMatrices:
    """The benchmark's canonical coefficient matrices, Appendix A. Each of shape (2, 2).

    Attributes
    ----------
    M : ndarray
        Mass matrix. [kg m^2, kg m]
    C1 : ndarray
        Velocity-damping-like matrix (multiplied by v). [kg m]
    K0 : ndarray
        Gravity-dependent stiffness (multiplied by g). [kg m]
    K2 : ndarray
        Velocity-dependent stiffness (multiplied by v^2). [kg]
    """

    M: np.ndarray
    C1: np.ndarray
    K0: np.ndarray
    K2: np.ndarray

    def __iter__(self):
        return iter((self.M, self.C1, self.K0, self.K2))


def _check_params(params) -> BenchmarkParameters:
    if not isinstance(params, BenchmarkParameters):
        raise ValidationError(f"params must be BenchmarkParameters, got {type(params).__name__}",
                              field="params", value=params, allowed="BenchmarkParameters")
    return params


def canonical_matrices(params: BenchmarkParameters) -> CanonicalMatrices:
    """M, C1, K0, K2 of the linearised equations from the 25 parameters.

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.

    Returns
    -------
    CanonicalMatrices
        Unpacks as ``M, C1, K0, K2``; each (2, 2), rows/columns [phi, delta].

    Notes
    -----
    Meijaard et al. 2007, Appendix A (docs/model/whipple.md, section 1): total mass and mass
    centre (T), front assembly (A = H + F), its inertia about the steering axis (lambda) and
    the products with x and z, the trail ratio mu = c cos(lam) / w, the wheels' gyrostatic
    coefficients S_R = IRyy / rR, S_F = IFyy / rF, and the static moment
    S_A = mA uA + mu mT xT.
    """
    p = _check_params(params)
    w, c, lam, rR, rF = p.w, p.c, p.lam, p.rR, p.rF
    sl, cl = math.sin(lam), math.cos(lam)
    IRzz, IFzz = p.IRxx, p.IFxx
    # whole bicycle, inertia about the rear contact
    mT = p.mR + p.mB + p.mH + p.mF
    xT = (p.xB * p.mB + p.xH * p.mH + w * p.mF) / mT
    zT = (-rR * p.mR + p.zB * p.mB + p.zH * p.mH - rF * p.mF) / mT
    ITxx = (p.IRxx + p.IBxx + p.IHxx + p.IFxx + p.mR * rR ** 2 + p.mB * p.zB ** 2
            + p.mH * p.zH ** 2 + p.mF * rF ** 2)
    ITxz = p.IBxz + p.IHxz - p.mB * p.xB * p.zB - p.mH * p.xH * p.zH + p.mF * w * rF
    ITzz = IRzz + p.IBzz + p.IHzz + IFzz + p.mB * p.xB ** 2 + p.mH * p.xH ** 2 + p.mF * w ** 2
    # front assembly, inertia about its own mass centre, then about the steering axis
    mA = p.mH + p.mF
    xA = (p.xH * p.mH + w * p.mF) / mA if mA > 0 else w
    zA = (p.zH * p.mH - rF * p.mF) / mA if mA > 0 else -rF
    IAxx = p.IHxx + p.IFxx + p.mH * (p.zH - zA) ** 2 + p.mF * (rF + zA) ** 2
    IAxz = p.IHxz - p.mH * (p.xH - xA) * (p.zH - zA) + p.mF * (w - xA) * (rF + zA)
    IAzz = p.IHzz + IFzz + p.mH * (p.xH - xA) ** 2 + p.mF * (w - xA) ** 2
    uA = (xA - w - c) * cl - zA * sl
    IAll = mA * uA ** 2 + IAxx * sl ** 2 + 2.0 * IAxz * sl * cl + IAzz * cl ** 2
    IAlx = -mA * uA * zA + IAxx * sl + IAxz * cl
    IAlz = mA * uA * xA + IAxz * sl + IAzz * cl
    mu = c / w * cl
    SR, SF = p.IRyy / rR, p.IFyy / rF
    ST = SR + SF
    SA = mA * uA + mu * mT * xT
    M = np.array([[ITxx, IAlx + mu * ITxz],
                  [IAlx + mu * ITxz, IAll + 2.0 * mu * IAlz + mu ** 2 * ITzz]])
    K0 = np.array([[mT * zT, -SA],
                   [-SA, -SA * sl]])
    K2 = np.array([[0.0, (ST - mT * zT) / w * cl],
                   [0.0, (SA + SF * sl) / w * cl]])
    C1 = np.array([[0.0, mu * ST + SF * cl + ITxz / w * cl - mu * mT * zT],
                   [-(mu * ST + SF * cl), IAlz / w * cl + mu * (SA + ITzz / w * cl)]])
    for a in (M, C1, K0, K2):
        a.setflags(write=False)
    return CanonicalMatrices(M, C1, K0, K2)


#: Meijaard et al. 2007, Table 1 (exact values).
BENCHMARK = BenchmarkParameters(
    w=1.02, c=0.08, lam=math.pi / 10.0, g=9.81,
    rR=0.3, mR=2.0, IRxx=0.0603, IRyy=0.12,
    xB=0.3, zB=-0.9, mB=85.0, IBxx=9.2, IByy=11.0, IBzz=2.8, IBxz=2.4,
    xH=0.9, zH=-0.7, mH=4.0, IHxx=0.05892, IHyy=0.06, IHzz=0.00708, IHxz=-0.00756,
    rF=0.35, mF=3.0, IFxx=0.1405, IFyy=0.28)


def _speeds(speeds):
    s = np.asarray(speeds, dtype=float)
    return stab._speeds_array(s, "speed"), s.ndim == 0


def state_matrix(params: BenchmarkParameters, speeds) -> np.ndarray:
    """State matrix A(v) for the states [phi, delta, phi_dot, delta_dot].

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speeds : float or array_like, shape (n,)
        Forward speeds v >= 0. [m/s]

    Returns
    -------
    ndarray, shape (n, 4, 4), or (4, 4) for a scalar speed
        A = [[0, I], [-M^-1 (g K0 + v^2 K2), -v M^-1 C1]]. [1/s, 1/s^2]
    """
    v, scalar = _speeds(speeds)
    M, C1, K0, K2 = canonical_matrices(params)
    minv = np.linalg.inv(M)
    vv = v[:, None, None]
    a = np.zeros((v.size, 4, 4))
    a[:, 0, 2] = a[:, 1, 3] = 1.0
    a[:, 2:, :2] = -(minv @ (params.g * K0) + vv ** 2 * (minv @ K2))
    a[:, 2:, 2:] = -vv * (minv @ C1)
    return a[0] if scalar else a


def input_matrix(params: BenchmarkParameters, speeds) -> np.ndarray:
    """Input matrix B for the inputs [T_phi, T_delta] (independent of speed).

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speeds : float or array_like, shape (n,)
        Forward speeds. [m/s]

    Returns
    -------
    ndarray, shape (n, 4, 2), or (4, 2) for a scalar speed
        [[0], [M^-1]]. [1/(kg m^2) and 1/(kg m)]
    """
    v, scalar = _speeds(speeds)
    b = np.zeros((v.size, 4, 2))
    b[:, 2:, :] = np.linalg.inv(canonical_matrices(params).M)
    return b[0] if scalar else b


#: Mode rules of the bicycle (docs/model/whipple.md, "Modes"): the weave is the oscillatory
#: pair, and below its birth speed v_d its two real parents, the two largest real roots; the
#: capsize is the slowest remaining real root, the castering the fastest.
RULES = stab.ModeRules(
    coordinates=(stab.Coordinate(name="roll", index=0), stab.Coordinate(name="steer", index=1)),
    rules=(stab.ModeRule(name="weave", oscillatory=True, prefer="slowest",
                         real_pair="least stable"),
           stab.ModeRule(name="capsize", oscillatory=False, prefer="slowest"),
           stab.ModeRule(name="castering", oscillatory=False, prefer="fastest")))


def modes(params: BenchmarkParameters, speeds) -> stab.Modes:
    """Eigenvalues, eigenvectors and labelled modes at every speed.

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speeds : array_like, shape (n,)
        Forward speeds. [m/s]

    Returns
    -------
    stability.Modes
        Labels "weave", "weave (real pair)", "capsize", "castering" (rules: :data:`RULES`).
    """
    v, _ = _speeds(speeds)
    return stab.compute_modes(v, state_matrix(params, v), RULES)


def mode_shape(params: BenchmarkParameters, modes: stab.Modes, name: str, *,
               reference: str | None = "roll", real_pair: bool = False) -> stab.ModeShape:
    """Roll, steer, yaw and lateral motion of a bicycle mode.

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle the modes belong to.
    modes : stability.Modes
        From :func:`modes`.
    name : str
        "weave", "capsize", "castering" (or "weave (real pair)").
    reference : str or None
        Coordinate normalised to 1 with phase 0: "roll", "steer", "yaw", "lateral", or None for
        the largest (lateral scaled by the wheelbase).
    real_pair : bool
        Count "<name> (real pair)" as the mode (see :meth:`stability.Modes.mode`).

    Returns
    -------
    stability.ModeShape
        Coordinates ("roll", "steer", "yaw", "lateral"): roll, steer and heading [rad], lateral
        displacement of the rear contact [m], per unit of the reference.

    Notes
    -----
    In a mode q = q0 exp(lambda t) the linearised kinematics psi' = (v delta + c delta')
    cos(lam) / w and y' = v psi give psi = (v / lambda + c) cos(lam) / w delta and
    y = v psi / lambda (docs/model/whipple.md, section 2). Where lambda is 0 (capsize exactly
    at v_c) the heading grows linearly in time and has no finite amplitude; lambda is then
    floored at 1e-12 1/s.
    """
    _check_params(params)
    track = modes.mode(name, real_pair=real_pair)
    n = modes.speeds.shape[0]
    rows = np.arange(n)
    col = np.where(track.present, track.column, 0)
    lam = modes.eigenvalues[rows, col]
    lam = np.where(np.abs(lam) < stab._TINY_RATE, stab._TINY_RATE, lam)
    v = modes.speeds
    roll = modes.eigenvectors[rows, 0, col]
    steer = modes.eigenvectors[rows, 1, col]
    yaw = (v / lam + params.c) * math.cos(params.lam) / params.w * steer
    lateral = v * yaw / lam
    return stab.shape_from_amplitudes(track, np.column_stack([roll, steer, yaw, lateral]),
                                      ("roll", "steer", "yaw", "lateral"),
                                      ("rad", "rad", "rad", "m"), [1.0, 1.0, 1.0, params.w],
                                      reference=reference)


# ------------------------------------------------------------------------- critical speeds

def _conv2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((a.shape[0] + b.shape[0] - 1, a.shape[1] + b.shape[1] - 1))
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i:i + b.shape[0], j:j + b.shape[1]] += a[i, j] * b
    return out


def _characteristic(params: BenchmarkParameters) -> np.ndarray:
    """c[j, l]: coefficient of s^j v^l in det(M s^2 + v C1 s + g K0 + v^2 K2), shape (5, 5)."""
    M, C1, K0, K2 = canonical_matrices(params)
    e = np.zeros((2, 2, 3, 3))
    e[:, :, 2, 0] = M
    e[:, :, 1, 1] = C1
    e[:, :, 0, 0] = params.g * K0
    e[:, :, 0, 2] = K2
    return _conv2(e[0, 0], e[1, 1]) - _conv2(e[0, 1], e[1, 0])


def _hurwitz3(c: np.ndarray, v):
    a = [np.polynomial.polynomial.polyval(v, c[j]) for j in range(5)]
    return a[1] * a[2] * a[3] - a[0] * a[3] ** 2 - a[4] * a[1] ** 2


@dataclass(frozen=True)
class CriticalSpeeds:
    """Critical speeds of the bicycle in [0, speed_max]; None where none in the range.

    Attributes
    ----------
    weave_birth : float or None
        v_d: the two real parents merge (double real root) into the weave pair. [m/s]
    weave_birth_eigenvalue : float or None
        The double root at v_d. [1/s]
    weave : float or None
        v_w: the weave's real part falls through zero (Hopf). [m/s]
    weave_frequency : float or None
        The weave's angular frequency at v_w. [rad/s]
    capsize : float or None
        v_c: the capsize root rises through zero, det(g K0 + v^2 K2) = 0. [m/s]
    """

    weave_birth: float | None
    weave_birth_eigenvalue: float | None
    weave: float | None
    weave_frequency: float | None
    capsize: float | None

    @property
    def self_stable(self) -> tuple[float, float] | None:
        """(v_w, v_c), the speed range of asymptotic stability, where v_w < v_c. [m/s]"""
        if self.weave is None or self.capsize is None or self.capsize <= self.weave:
            return None
        return (self.weave, self.capsize)


def _check_max(speed_max, grid):
    if isinstance(speed_max, bool) or not isinstance(speed_max, (int, float, np.floating)) \
            or not math.isfinite(speed_max) or not 0 < speed_max <= 1000:
        raise ValidationError(f"speed_max = {speed_max!r} m/s is out of range: allowed (0, 1000] "
                              "m/s", field="speed_max", value=speed_max, unit="m/s",
                              allowed="(0, 1000] m/s")
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or not 10 <= grid <= 10**6:
        raise ValidationError(f"grid = {grid!r} is out of range: allowed 10 to 1e6 points",
                              field="grid", value=grid, allowed="integer in [10, 1e6]")


def critical_speeds(params: BenchmarkParameters, speed_max: float = 10.0, *,
                    grid: int = 2000) -> CriticalSpeeds:
    """v_d, v_w and v_c of the bicycle in [0, speed_max].

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speed_max : float
        Top of the speed range searched. [m/s]
    grid : int
        Number of bracketing intervals in (0, speed_max]. [-]

    Returns
    -------
    CriticalSpeeds

    Notes
    -----
    Meijaard et al. 2007, section 6. With p(s, v) = det(M s^2 + v C1 s + g K0 + v^2 K2)
    = sum a_j(v) s^j:

    - v_w: root of the Routh-Hurwitz determinant a1 a2 a3 - a0 a3^2 - a4 a1^2 (a pair of roots
      on the imaginary axis), bracketed on the grid, refined by Brent's method, kept where the
      weave's real part falls through zero;
    - v_c: root of a0(v) = det(g K0 + v^2 K2), a polynomial in v^2, where the capsize root
      rises through zero;
    - v_d: where the weave's two real parents meet, the solution of p = dp/ds = 0 by Newton's
      method in (s, v) from the grid bracket (the double root makes eigenvalues there accurate
      to sqrt(eps) only; the polynomial system is regular).
    """
    from scipy.optimize import brentq

    _check_params(params)
    _check_max(speed_max, grid)
    c = _characteristic(params)
    v = np.linspace(0.0, speed_max, grid + 1)
    md = modes(params, v)
    weave = md.mode("weave")
    capsize = md.mode("capsize")

    # v_d: weave pair first present after its real pair
    v_d = lam_d = None
    born = np.nonzero(~weave.present[:-1] & weave.present[1:]
                      & md.mode("weave", real_pair=True).present[:-1])[0]
    if born.size:
        i = born[0]
        s, x = float(weave.eigenvalue[i + 1].real), float(v[i + 1])
        P = np.polynomial.polynomial
        cs, cv = P.polyder(c, axis=0), P.polyder(c, axis=1)
        css, csv = P.polyder(cs, axis=0), P.polyder(cs, axis=1)
        for _ in range(60):
            f = np.array([P.polyval2d(s, x, c), P.polyval2d(s, x, cs)])
            jac = np.array([[P.polyval2d(s, x, cs), P.polyval2d(s, x, cv)],
                            [P.polyval2d(s, x, css), P.polyval2d(s, x, csv)]])
            ds, dx = np.linalg.solve(jac, -f)
            s, x = s + ds, x + dx
            if abs(dx) <= 1e-15 * max(1.0, abs(x)) and abs(ds) <= 1e-15 * max(1.0, abs(s)):
                break
        if v[i] - 1e-9 <= x <= v[i + 1] + 1e-9:
            v_d, lam_d = float(x), float(s)

    # v_w: Hurwitz determinant roots where the weave becomes stable
    v_w = om_w = None
    h = _hurwitz3(c, v)
    for i in np.nonzero(np.sign(h[1:-1]) * np.sign(h[2:]) < 0)[0] + 1:
        root = brentq(lambda x: _hurwitz3(c, x), v[i], v[i + 1], xtol=1e-15, rtol=1e-15)
        if weave.present[i] and weave.present[i + 1] and weave.real[i] > 0 >= weave.real[i + 1]:
            v_w = float(root)
            om_w = float(abs(modes(params, [v_w]).mode("weave").eigenvalue[0].imag))
            break

    # v_c: det(g K0 + v^2 K2) = a0(v) = 0, a polynomial in u = v^2
    v_c = None
    P = np.polynomial.polynomial
    a0, da0 = c[0], P.polyder(c[0])
    even = a0[::2]  # a0 has only even powers of v
    u_roots = np.roots(even[::-1]) if np.any(even[1:] != 0) else np.array([])
    for u in np.sort(u_roots[np.isreal(u_roots)].real):
        if not 0 < u <= speed_max ** 2:
            continue
        root = math.sqrt(u)
        for _ in range(3):  # Newton polish of the companion-matrix root
            slope = P.polyval(root, da0)
            if slope != 0:
                root -= P.polyval(root, a0) / slope
        j = int(np.searchsorted(v, root))
        lo, hi = max(j - 1, 0), min(j + 1, v.size - 1)
        if capsize.present[lo] and capsize.present[hi] and capsize.real[lo] < 0 <= capsize.real[hi]:
            v_c = float(root)
            break
    return CriticalSpeeds(v_d, lam_d, v_w, om_w, v_c)


# ----------------------------------------------------------------------------- steady turn

@array_equality
@dataclass(frozen=True)
class SteadyTurn:
    """Linear steady turn, (g K0 + v^2 K2) [phi, delta] = [0, T_delta]; arrays of speed's shape.

    Attributes
    ----------
    speed : ndarray
        [m/s]
    steer_torque : ndarray
        T_delta. [N m]
    roll : ndarray
        phi (positive: leaning right). [rad]
    steer : ndarray
        delta (positive: steered right). [rad]
    curvature : ndarray
        Path curvature of the rear contact, delta cos(lam) / w (positive: turning right).
        [1/m]
    yaw_rate : ndarray
        v * curvature. [rad/s]
    """

    speed: np.ndarray
    steer_torque: np.ndarray
    roll: np.ndarray
    steer: np.ndarray
    curvature: np.ndarray
    yaw_rate: np.ndarray


def _stiffness(params, v):
    _, _, K0, K2 = canonical_matrices(params)
    return params.g * K0 + (v ** 2)[..., None, None] * K2


def _turn(params, v, torque, roll, steer):
    curv = steer * math.cos(params.lam) / params.w
    return SteadyTurn(v, torque, roll, steer, curv, v * curv)


def _finite(name, value, unit):
    x = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValidationError(f"{name} must be finite, got {value!r}", field=name, value=value,
                              unit=unit, allowed="finite numbers")
    return x


def steady_turn(params: BenchmarkParameters, speed, steer_torque) -> SteadyTurn:
    """Roll and steer held by a constant steer torque (roll torque zero), linear model.

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speed : float or array_like
        Forward speed. [m/s]
    steer_torque : float or array_like
        T_delta, broadcast against ``speed``. [N m]

    Returns
    -------
    SteadyTurn
        Arrays of the broadcast shape (0-d for scalars).

    Raises
    ------
    ValidationError
        Where g K0 + v^2 K2 is singular (at v_c, where a hands-free turn exists, and at v = 0
        for any torque that cannot be held by lean alone): use :func:`steady_turn_at_roll`.

    Notes
    -----
    Meijaard et al. 2007, the linearised equations of motion with q'' = q' = 0 (a steady
    turn of the linear model); docs/model/whipple.md, section 3.
    """
    _check_params(params)
    v = np.asarray(speed, dtype=float)
    _speeds(v.ravel())
    t = _finite("steer_torque", steer_torque, "N m")
    v, t = np.broadcast_arrays(v, t)
    k = _stiffness(params, v)
    det = k[..., 0, 0] * k[..., 1, 1] - k[..., 0, 1] * k[..., 1, 0]
    size = np.max(np.abs(k), axis=(-1, -2)) ** 2
    bad = np.abs(det) <= 1e-12 * size
    if bad.any():
        vb = float(v[bad].ravel()[0])
        raise ValidationError(f"speed = {vb!r} m/s: g K0 + v^2 K2 is singular, no unique steady "
                              "turn for a given steer torque (a hands-free turn exists at the "
                              "capsize speed)", field="speed", value=vb, unit="m/s",
                              allowed="speeds where det(g K0 + v^2 K2) != 0")
    roll = -k[..., 0, 1] * t / det
    steer = k[..., 0, 0] * t / det
    return _turn(params, v, t, roll, steer)


def steady_turn_at_roll(params: BenchmarkParameters, speed, roll) -> SteadyTurn:
    """Steer and steer torque of the linear steady turn at a given roll angle.

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speed : float or array_like
        Forward speed. [m/s]
    roll : float or array_like
        phi, broadcast against ``speed``. [rad]

    Returns
    -------
    SteadyTurn
        From the roll row of the equations,
        delta = -(g K0 + v^2 K2)[0, 0] phi / (g K0 + v^2 K2)[0, 1]; then T_delta from the
        steer row. At v_c the torque vanishes: a hands-free turn.

    Raises
    ------
    ValidationError
        Where (g K0 + v^2 K2)[0, 1] = 0 (no steer angle balances the lean).
    """
    _check_params(params)
    v = np.asarray(speed, dtype=float)
    _speeds(v.ravel())
    phi = _finite("roll", roll, "rad")
    v, phi = np.broadcast_arrays(v, phi)
    k = _stiffness(params, v)
    bad = k[..., 0, 1] == 0.0
    if bad.any():
        vb = float(v[bad].ravel()[0])
        raise ValidationError(f"speed = {vb!r} m/s: steer exerts no roll moment, no steady turn",
                              field="speed", value=vb, unit="m/s",
                              allowed="speeds where (g K0 + v^2 K2)[0, 1] != 0")
    steer = -k[..., 0, 0] * phi / k[..., 0, 1]
    torque = k[..., 1, 0] * phi + k[..., 1, 1] * steer
    return _turn(params, v, torque, phi, steer)


# -------------------------------------------------------------------------------- response

@array_equality
@dataclass(frozen=True)
class SteerResponse:
    """Response of the bicycle to a steer-torque history at constant speed.

    Attributes
    ----------
    speed : float
        [m/s]
    time : ndarray, shape (N,)
        [s]
    steer_torque : ndarray, shape (N,)
        T_delta, held from each sample to the next. [N m]
    roll, steer : ndarray, shape (N,)
        phi, delta (positive right). [rad]
    roll_rate, steer_rate : ndarray, shape (N,)
        [rad/s]
    yaw : ndarray, shape (N,)
        Heading psi of the rear frame, psi' = (v delta + c delta') cos(lam) / w. [rad]
    yaw_rate : ndarray, shape (N,)
        [rad/s]
    x, y : ndarray, shape (N,)
        Rear contact point on the road: x = v t forward, y' = v psi to the right (linear). [m]
    """

    speed: float
    time: np.ndarray
    steer_torque: np.ndarray
    roll: np.ndarray
    steer: np.ndarray
    roll_rate: np.ndarray
    steer_rate: np.ndarray
    yaw: np.ndarray
    yaw_rate: np.ndarray
    x: np.ndarray
    y: np.ndarray


def steer_torque_response(params: BenchmarkParameters, speed: float, steer_torque,
                          time) -> SteerResponse:
    """Exact linear response to a steer torque held constant between samples, from rest upright.

    Parameters
    ----------
    params : BenchmarkParameters
        The bicycle.
    speed : float
        Forward speed. [m/s]
    steer_torque : array_like, shape (N,)
        T_delta at each sample (build with :func:`stability.pulse`, ``step``, ``doublet``).
        [N m]
    time : array_like, shape (N,)
        Uniform sample times. [s]

    Returns
    -------
    SteerResponse

    Notes
    -----
    The states [phi, delta, phi', delta'] are extended with the heading psi and the lateral
    position y of the rear contact, psi' = (v delta + c delta') cos(lam) / w (Meijaard et al.
    2007, the rear frame's yaw kinematics, linearised) and y' = v psi, and integrated by
    :func:`stability.response`.
    """
    v, scalar = _speeds(speed)
    if not scalar:
        raise ValidationError("speed must be a single number for a time response", field="speed",
                              value=np.shape(speed), unit="m/s", allowed="a scalar [0, inf) m/s")
    vs = float(v[0])
    a4, b4 = state_matrix(params, vs), input_matrix(params, vs)
    a = np.zeros((6, 6))
    a[:4, :4] = a4
    cl = math.cos(params.lam) / params.w
    a[4, 1], a[4, 3] = vs * cl, params.c * cl
    a[5, 4] = vs
    b = np.zeros((6, 1))
    b[:4, 0] = b4[:, 1]
    r = stab.response(a, b, steer_torque, time)
    x = r.states
    yaw_rate = a[4] @ x.T
    return SteerResponse(vs, r.time, r.inputs[:, 0], x[:, 0], x[:, 1], x[:, 2], x[:, 3], x[:, 4],
                         yaw_rate, vs * r.time, x[:, 5])
