"""Steady turning (thesis section 2): the published steadyturning.m and the corrected model.

Inputs are the roll angle phi and the steering angle delta (handlebar rotation
about the steering axis), arrays that broadcast together (a 2-D grid from a
column and a row). Outputs have the broadcast shape.

``"published"`` -- :func:`turn_published`, the listing of 2.1.2 as printed, with
    delta as the input the listing calls ``l`` (MODEL.md 4).

``"corrected"`` -- :func:`turn_corrected`, MODEL.md 5: force-per-radian tyre law
    with the front camber, exact kinematic steering angle, radius without double
    counting, the yaw-consistent front force, the product of inertia, roll balance
    with wheel gyroscopics, fork offset from the trail, and the rider's torque from
    the front assembly's balance about the steering axis. The sideslips
    (lambda_f, lambda_r) are the two unknowns left once every equilibrium is
    substituted; they are found by Newton iterations on whole arrays.

Coordinates (Tables 7-8): origin C at the turn centre, X along the rear frame's
heading, Y towards the centre, Z as the thesis's Z_G = -h cos(phi) implies; in
the torque computation vectors use z up. Positive roll and steer turn towards +Y.

Points outside the domain, or where no steady turn exists, are masked: ``valid``
is False, ``reason`` says why, and their numbers are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from .errors import ValidationError
from .machine import mass_properties
from .setup import Setup

__all__ = ["REASONS", "TurningResult", "turn_published", "turn_corrected", "turn", "turn_reference",
           "ideal_roll", "roll_angle", "combined_cg_offset", "VARIANTS"]

VARIANTS = ("published", "corrected")

#: Why a point is masked, indexed by ``TurningResult.status`` (0: valid).
REASONS = ("",
           "roll angle must be between 0 and 90 degrees (0 is straight running: no turn)",
           "steering angle must be above 0 and within the steering lock",
           "no steady turn: the tyres' sideslips leave no positive turn radius",
           "no steady turn: the roll balance has no solution (centre of gravity past the turn centre)",
           "no steady turn found: the solver did not converge")
_ROLL, _STEER, _RADIUS, _BALANCE, _SOLVER = 1, 2, 3, 4, 5


@dataclass(frozen=True)
class TurningResult:
    """Steady-turn state at every (roll, steer) point; arrays of the broadcast shape.

    Attributes
    ----------
    variant : str
    roll, steer : ndarray
        The inputs phi and delta. [rad]
    status : ndarray of int8
        0 where a steady turn was found, else an index into :data:`REASONS`;
        ``valid`` and ``reason`` are derived from it.
    front_sideslip, rear_sideslip : ndarray
        lambda_f, lambda_r. [rad]
    kinematic_steer : ndarray
        Steering angle on the road plane, Delta. [rad]
    effective_steer : ndarray
        Delta - lambda_f + lambda_r (the listing's A). [rad]
    radius : ndarray
        Turn radius of the rear contact point R_cr. [m]
    speed : ndarray
        Forward speed of the rear contact, Omega R_cr. [m/s]
    yaw_rate : ndarray
        Omega. [rad/s]
    cg_x, cg_y, cg_z : ndarray
        X_G, Y_G, Z_G of Table 8. [m]
    drag : ndarray [N]
    front_load, rear_load : ndarray
        N_f, N_r. [N]
    front_lateral, rear_lateral : ndarray
        F_sf, F_sr, positive towards the turn centre. [N]
    thrust : ndarray
        Driving force S that holds the speed. [N]
    normal_trail : ndarray [m]
    front_camber : ndarray
        beta. [rad]
    torque : ndarray
        Published: the listing's M. Corrected: the rider's handlebar torque,
        positive turning the handlebar into the turn; the sum of the four parts. [N m]
    torque_tyre, torque_gyro, torque_weight, torque_centrifugal : ndarray
        The rider torque's parts from the front tyre forces, the front wheel's
        gyroscopic moment, and the front assembly's weight and centrifugal force.
        Published: ``torque_tyre`` is M and the others are 0. [N m]
    iterations : int
        Newton iterations used (0 for the closed-form published model).
    """

    variant: str
    roll: np.ndarray
    steer: np.ndarray
    status: np.ndarray
    front_sideslip: np.ndarray
    rear_sideslip: np.ndarray
    kinematic_steer: np.ndarray
    effective_steer: np.ndarray
    radius: np.ndarray
    speed: np.ndarray
    yaw_rate: np.ndarray
    cg_x: np.ndarray
    cg_y: np.ndarray
    cg_z: np.ndarray
    drag: np.ndarray
    front_load: np.ndarray
    rear_load: np.ndarray
    front_lateral: np.ndarray
    rear_lateral: np.ndarray
    thrust: np.ndarray
    normal_trail: np.ndarray
    front_camber: np.ndarray
    torque: np.ndarray
    torque_tyre: np.ndarray
    torque_gyro: np.ndarray
    torque_weight: np.ndarray
    torque_centrifugal: np.ndarray
    iterations: int = 0

    @property
    def valid(self):
        """True where a steady turn exists. [bool]"""
        return self.status == 0

    @property
    def reason(self):
        """Why each point is masked, empty where valid. [str]"""
        out = np.asarray(REASONS)[self.status]
        return str(out) if out.ndim == 0 else out


_ARRAY_FIELDS = [f.name for f in fields(TurningResult)
                 if f.name not in ("variant", "roll", "steer", "status", "iterations")]


def _inputs(setup: Setup, roll, steer):
    try:
        phi, delta = np.broadcast_arrays(np.asarray(roll, dtype=float), np.asarray(steer, dtype=float))
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"roll and steer must be numbers or arrays that broadcast: {exc}",
                              field="roll/steer") from None
    if phi.size > 4_000_000:
        raise ValidationError(f"{phi.size} points requested; allowed at most 4000000", field="roll/steer")
    status = np.zeros(phi.shape, dtype=np.int8)
    bad_roll = ~(np.isfinite(phi) & (phi > 0) & (phi < math.pi / 2))
    bad_steer = ~(np.isfinite(delta) & (delta > 0) & (delta <= setup.chassis.steering_lock))
    status[bad_steer] = _STEER
    status[bad_roll] = _ROLL
    ok = status == 0
    # Masked inputs are replaced by a harmless point so the vector maths stays finite.
    phi_c = np.where(ok, phi, 0.5)
    delta_c = np.where(ok, delta, 0.1)
    return phi, delta, phi_c, delta_c, ok, status


def _finish(variant, phi, delta, ok, status, values: dict, iterations=0) -> TurningResult:
    out = {}
    all_ok = bool(np.all(ok))
    for k in _ARRAY_FIELDS:
        arr = np.broadcast_to(np.asarray(values[k], dtype=float), phi.shape)
        # Masked points are NaN; ``status`` says why.
        arr = np.array(arr) if all_ok else np.where(ok, arr, np.nan)
        out[k] = float(arr) if arr.ndim == 0 else arr
    scalar = phi.ndim == 0
    return TurningResult(variant=variant, roll=float(phi) if scalar else phi,
                         steer=float(delta) if scalar else delta,
                         status=np.int8(status) if scalar else status, iterations=iterations, **out)


# ---------------------------------------------------------------- published

def turn_published(setup: Setup, roll, steer) -> TurningResult:
    """steadyturning.m as printed (thesis 2.1.2; MODEL.md 4), vectorized.

    The listing's own quirks are kept on purpose: sideslips ``(1-K_phi)*phi/K_lambda``,
    small-angle steering ``cos(eps) delta / cos(phi)``, the radius that subtracts
    lambda_f twice, V = sqrt(g tan(phi) R_cr), the product of inertia with I_xr,
    the sign of F_sf, offset d = 0 and M = -(F_sf cos(beta) - N_f sin(beta)) a_n.
    Only the rear assembly's mass enters (M_r = 217.5 kg, Table 9).

    Parameters
    ----------
    setup : Setup
    roll : array_like
        Roll angle phi, in (0, pi/2). [rad]
    steer : array_like
        Steering angle delta, in (0, steering lock]. [rad]
    """
    phi_in, delta_in, fi, L, ok, status = _inputs(setup, roll, steer)
    c, v = setup.chassis, setup.vehicle
    g, p, E, m, h, b = 9.8, v.wheelbase, c.caster, c.rear_mass, c.rear_cg_height, c.rear_cg_from_rear
    lf = (1 - c.front_camber_stiffness) * fi / c.front_cornering_stiffness
    lr = (1 - c.rear_camber_stiffness) * fi / c.rear_cornering_stiffness
    cfi, sfi, cL, sL = np.cos(fi), np.sin(fi), np.cos(L), np.sin(L)
    clr, slr = np.cos(lr), np.sin(lr)
    A = math.cos(E) * L / cfi + lr - lf
    cA, sA = np.cos(A), np.sin(A)
    with np.errstate(divide="ignore", invalid="ignore"):
        rcr = p / (np.tan(A - lf) * clr + slr)
        speed = np.sqrt(sfi / cfi * g * rcr)
        omega = speed / rcr
    om2 = omega * omega
    xr = -rcr * slr
    yr = -rcr * clr
    xg = b + xr
    yg = h * sfi + yr
    zg = -h * cfi
    fa = 0.5 * v.air_density * v.drag_area * speed * speed
    ixz = m * xg * zg + c.rear_roll_inertia * cfi
    nf = (-ixz * om2 + m * g * xg - m * g * xr + fa * zg) / p
    nr = m * g - nf
    den = (p + xr) * cA + yr * sA - xr * cA - yr * sA
    fsf = (-m * yg * om2 * xr + fa * yg + m * xg * om2 * yr - fa * yr) / den
    fsr = -m * yg * om2 - fsf * cA
    s = fsf * sA - m * xg * om2 + fa
    se = math.sin(E)
    an = setup.published.front_wheel_radius * cL * se / np.sqrt(1 - (sL * se) ** 2)
    beta = np.arcsin(cL * sfi + cfi * sL * se)
    torque = -(fsf * np.cos(beta) - nf * np.sin(beta)) * an
    no_turn = ok & ~(np.isfinite(rcr) & (rcr > 0) & np.isfinite(torque))
    status[no_turn] = _RADIUS
    ok = ok & ~no_turn
    kin = math.cos(E) * L / cfi
    zero = np.zeros_like(fi)
    return _finish("published", phi_in, delta_in, ok, status, dict(
        front_sideslip=lf, rear_sideslip=lr, kinematic_steer=kin, effective_steer=A, radius=rcr,
        speed=speed, yaw_rate=omega, cg_x=xg, cg_y=yg, cg_z=zg, drag=fa, front_load=nf, rear_load=nr,
        front_lateral=fsf, rear_lateral=fsr, thrust=s, normal_trail=an, front_camber=beta,
        torque=torque, torque_tyre=torque, torque_gyro=zero, torque_weight=zero,
        torque_centrifugal=zero))


# ---------------------------------------------------------------- corrected

def _kinematics(c, phi, delta):
    """Kinematic steering angle Delta and front camber beta (MODEL.md 5.4), exact."""
    se, ce = math.sin(c.caster), math.cos(c.caster)
    kin = np.arctan(np.sin(delta) * ce / (np.cos(phi) * np.cos(delta) - np.sin(phi) * np.sin(delta) * se))
    beta = np.arcsin(np.clip(np.cos(delta) * np.sin(phi) + np.cos(phi) * np.sin(delta) * se, -1, 1))
    return kin, beta


def _state(setup: Setup, phi, kin, lam_f, lam_r):
    """Everything that follows from the sideslips by the equilibrium equations.

    Radius from geometry (5.4), yaw rate from the roll balance with gyroscopics
    (5.6), F_sf from the yaw equation (5.2), F_sr from the Y equation.
    """
    c, v, mp = setup.chassis, setup.vehicle, mass_properties(setup)
    g, p, m, h, b = v.gravity, v.wheelbase, c.rear_mass, c.rear_cg_height, c.rear_cg_from_rear
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rcr = p / (np.tan(kin - lam_f) * np.cos(lam_r) + np.sin(lam_r))
        xr = -rcr * np.sin(lam_r)
        yr = -rcr * np.cos(lam_r)
        xg, yg = b + xr, h * np.sin(phi) + yr
        rg = -yg
        r_front = np.hypot(p + xr, yr)
        righting = np.cos(phi) * (m * h * rg + c.rear_wheel_inertia * rcr / mp.rear_wheel_radius
                                  + c.front_wheel_inertia * r_front / mp.front_wheel_radius)
        omega2 = m * g * h * np.sin(phi) / righting
        speed2 = omega2 * rcr ** 2
        fa = 0.5 * v.air_density * v.drag_area * speed2
        fsf = (m * omega2 * (xr * yg - yr * xg) + fa * (yr - yg)) / (p * np.cos(kin))
        fsr = m * omega2 * rg - fsf * np.cos(kin)
    return dict(rcr=rcr, xr=xr, yr=yr, xg=xg, yg=yg, rg=rg, r_front=r_front, omega2=omega2,
                fa=fa, fsf=fsf, fsr=fsr)


def _residual(setup, phi, kin, beta, lam_f, lam_r):
    """Tyre-law residuals (K_lambda lambda + K_phi gamma - F_s) / (m g), and the state."""
    c = setup.chassis
    st = _state(setup, phi, kin, lam_f, lam_r)
    scale = c.rear_mass * setup.vehicle.gravity
    r1 = (c.front_cornering_stiffness * lam_f + c.front_camber_stiffness * beta - st["fsf"]) / scale
    r2 = (c.rear_cornering_stiffness * lam_r + c.rear_camber_stiffness * phi - st["fsr"]) / scale
    good = np.isfinite(r1) & np.isfinite(r2) & (st["rcr"] > 0) & (st["omega2"] > 0) & (st["rg"] > 0)
    return r1, r2, good, st


def _newton(setup, phi, kin, beta, tol, max_iter):
    """Vectorized Newton on (lambda_f, lambda_r) with a finite-difference Jacobian."""
    lf = np.zeros_like(phi)
    lr = np.zeros_like(phi)
    r1, r2, good, _ = _residual(setup, phi, kin, beta, lf, lr)
    done = good & (np.maximum(np.abs(r1), np.abs(r2)) < tol)
    h = 1e-7
    it = 0
    for it in range(1, max_iter + 1):
        act = ~done & good
        if not act.any():
            break
        ia = np.flatnonzero(act)
        p_, k_, b_, f_, r_ = phi[ia], kin[ia], beta[ia], lf[ia], lr[ia]
        a1, a2 = r1[ia], r2[ia]
        f1, f2, _, _ = _residual(setup, p_, k_, b_, f_ + h, r_)
        g1, g2, _, _ = _residual(setup, p_, k_, b_, f_, r_ + h)
        j11, j21 = (f1 - a1) / h, (f2 - a2) / h
        j12, j22 = (g1 - a1) / h, (g2 - a2) / h
        det = j11 * j22 - j12 * j21
        with np.errstate(divide="ignore", invalid="ignore"):
            df = (-a1 * j22 + a2 * j12) / det
            dr = (-a2 * j11 + a1 * j21) / det
        step = np.maximum(np.abs(df), np.abs(dr))
        shrink = np.where(step > 0.05, 0.05 / step, 1.0)
        lam = np.ones_like(df)
        n1, n2, ng, nf_, nr_ = a1, a2, np.zeros(ia.size, bool), f_, r_
        # Backtrack where the full step leaves the domain or does not reduce the residual.
        pending = np.isfinite(df) & np.isfinite(dr)
        for _ in range(12):
            if not pending.any():
                break
            ip = np.flatnonzero(pending)
            tf = f_[ip] + lam[ip] * shrink[ip] * df[ip]
            tr = r_[ip] + lam[ip] * shrink[ip] * dr[ip]
            t1, t2, tg, _ = _residual(setup, p_[ip], k_[ip], b_[ip], tf, tr)
            better = tg & (np.maximum(np.abs(t1), np.abs(t2)) <
                           (1 - 1e-4 * lam[ip]) * np.maximum(np.abs(a1[ip]), np.abs(a2[ip])) + 1e-15)
            acc = ip[better]
            n1, n2 = n1.copy(), n2.copy()
            n1[acc], n2[acc], ng[acc] = t1[better], t2[better], True
            nf_, nr_ = nf_.copy(), nr_.copy()
            nf_[acc], nr_[acc] = tf[better], tr[better]
            pending[acc] = False
            lam[ip[~better]] *= 0.5
        stalled = ~ng
        lf[ia], lr[ia] = nf_, nr_
        r1[ia], r2[ia] = n1, n2
        conv = ng & (np.maximum(np.abs(n1), np.abs(n2)) < tol)
        done[ia[conv]] = True
        good[ia[stalled]] = False
    return lf, lr, done, it


def turn_corrected(setup: Setup, roll, steer, *, tol: float = 1e-13, max_iter: int = 40) -> TurningResult:
    """The corrected steady-turning model (MODEL.md 5), vectorized.

    Parameters
    ----------
    setup : Setup
    roll : array_like
        Roll angle phi, in (0, pi/2). [rad]
    steer : array_like
        Handlebar steering angle delta, in (0, steering lock]. [rad]
    tol : float
        Convergence bound on both tyre-law residuals, relative to M_r g. [-]
    max_iter : int
        Newton iterations at most.

    Notes
    -----
    Given (lambda_f, lambda_r): R_cr = p / (tan(Delta - lambda_f) cos(lambda_r) + sin(lambda_r));
    Omega^2 = m g h sin(phi) / (cos(phi) [m h R_G + I_wr R_cr/R_r + I_wf R_f'/R_f]) with
    R_G = R_cr cos(lambda_r) - h sin(phi) and R_f' the front contact's distance from the centre;
    F_sf = [m Omega^2 (X_r Y_G - Y_r X_G) + F_A (Y_r - Y_G)] / (p cos(Delta)); F_sr = m Omega^2 R_G
    - F_sf cos(Delta). Newton solves F_sf = K_lf lambda_f + K_phif beta and F_sr = K_lr lambda_r +
    K_phir phi. Then N_f = (m g b - I_XZ Omega^2 + F_A Z_G)/p with I_XZ = m X_G Z_G + I_xz cos(phi)
    (5.3), and S from the X equation. Only the rear assembly's mass enters the vehicle balance
    (5.8); the front assembly enters the steering balance (5.7).
    """
    phi_in, delta_in, phi, delta, ok, status = _inputs(setup, roll, steer)
    shape = phi.shape
    phi, delta = phi.ravel(), delta.ravel()
    okf, statusf = ok.ravel().copy(), status.ravel().copy()
    kin, beta = _kinematics(setup.chassis, phi, delta)
    lf, lr, done, iters = _newton(setup, phi, kin, beta, tol, max_iter)
    _, _, good, st = _residual(setup, phi, kin, beta, lf, lr)
    bad_radius = okf & ~(st["rcr"] > 0)
    bad_balance = okf & ~bad_radius & ~((st["omega2"] > 0) & (st["rg"] > 0))
    bad_solver = okf & ~bad_radius & ~bad_balance & ~(done & good)
    statusf[bad_radius] = _RADIUS
    statusf[bad_balance] = _BALANCE
    statusf[bad_solver] = _SOLVER
    okf &= ~(bad_radius | bad_balance | bad_solver)
    vals = _outputs(setup, phi, delta, kin, beta, lf, lr, st)
    vals = {k: np.asarray(x).reshape(shape) for k, x in vals.items()}
    return _finish("corrected", phi_in, delta_in, okf.reshape(shape), statusf.reshape(shape), vals, iters)


def _outputs(setup, phi, delta, kin, beta, lf, lr, st) -> dict:
    """Loads, thrust and the steering balance from a solved state (MODEL.md 5.3, 5.5, 5.7)."""
    c, v, mp = setup.chassis, setup.vehicle, mass_properties(setup)
    g, p, m, h, b = v.gravity, v.wheelbase, c.rear_mass, c.rear_cg_height, c.rear_cg_from_rear
    se, ce = math.sin(c.caster), math.cos(c.caster)
    with np.errstate(invalid="ignore", over="ignore"):
        omega = np.sqrt(st["omega2"])
        zg = -h * np.cos(phi)
        ixz = m * st["xg"] * zg + c.rear_product_inertia * np.cos(phi)
        nf = (m * g * b - ixz * st["omega2"] + st["fa"] * zg) / p
        nr = m * g - nf
        thrust = st["fsf"] * np.sin(kin) - m * st["xg"] * st["omega2"] + st["fa"]
        an = mp.front_wheel_radius * (np.cos(phi) * np.cos(delta) * se - np.sin(phi) * np.sin(delta)) \
            / np.cos(beta) - c.fork_offset(mp.front_wheel_radius)
        tyre = (st["fsf"] * np.cos(beta) - nf * np.sin(beta)) * an
        # Front wheel spin axis (z up): the body y axis turned by delta about the steering axis, then rolled.
        sd, cd, sp, cp = np.sin(delta), np.cos(delta), np.sin(phi), np.cos(phi)
        n_x = -ce * sd
        n_y = cd * cp - se * sd * sp
        spin = omega * st["r_front"] / mp.front_wheel_radius
        gyro = c.front_wheel_inertia * spin * omega * (cp * cd * se - sp * sd)
        weight = -c.front_cg_offset * c.front_mass * g * np.sin(beta)
        # Front assembly centre: on the steering axis at height h_f, e ahead of it (body frame, z up).
        x_b = p + c.trail - c.front_cg_height * se / ce + c.front_cg_offset * ce * cd
        y_b = c.front_cg_offset * sd
        z_b = c.front_cg_height + c.front_cg_offset * se * cd
        gx = st["xr"] + x_b
        gy = st["yr"] + y_b * cp + z_b * sp
        centrifugal = -c.front_cg_offset * c.front_mass * st["omega2"] * (gx * n_x + gy * n_y)
    return dict(front_sideslip=lf, rear_sideslip=lr, kinematic_steer=kin, effective_steer=kin - lf + lr,
                radius=st["rcr"], speed=omega * st["rcr"], yaw_rate=omega, cg_x=st["xg"], cg_y=st["yg"],
                cg_z=zg, drag=st["fa"], front_load=nf, rear_load=nr, front_lateral=st["fsf"],
                rear_lateral=st["fsr"], thrust=thrust, normal_trail=an, front_camber=beta,
                torque=tyre + gyro + weight + centrifugal, torque_tyre=tyre, torque_gyro=gyro,
                torque_weight=weight, torque_centrifugal=centrifugal)


def turn_reference(setup: Setup, roll: float, steer: float) -> TurningResult:
    """The corrected model solved point by point with :func:`scipy.optimize.root`.

    Slow; it exists to check :func:`turn_corrected` and to benchmark it.
    """
    from scipy.optimize import root

    phi = np.array([float(roll)])
    delta = np.array([float(steer)])
    kin, beta = _kinematics(setup.chassis, phi, delta)

    def fun(x):
        r1, r2, _, _ = _residual(setup, phi, kin, beta, np.array([x[0]]), np.array([x[1]]))
        return [r1[0], r2[0]]

    sol = root(fun, [0.0, 0.0], method="hybr", options={"xtol": 1e-13})
    lf, lr = np.array([sol.x[0]]), np.array([sol.x[1]])
    r1, r2, good, st = _residual(setup, phi, kin, beta, lf, lr)
    # hybr may report a stall at an xtol it cannot reach although the residual vanished.
    ok = np.array(bool(good[0] and max(abs(r1[0]), abs(r2[0])) < 1e-11))
    status = np.array(0 if ok else _SOLVER, dtype=np.int8)
    vals = {k: x[0] for k, x in _outputs(setup, phi, delta, kin, beta, lf, lr, st).items()}
    return _finish("corrected", np.asarray(float(roll)), np.asarray(float(steer)), ok, status, vals,
                   int(sol.nfev))


def turn(setup: Setup, roll, steer, variant: str) -> TurningResult:
    """Either variant, checked by name so the two cannot be mixed silently."""
    if variant == "published":
        return turn_published(setup, roll, steer)
    if variant == "corrected":
        return turn_corrected(setup, roll, steer)
    raise ValidationError(f"variant = {variant!r}: allowed {', '.join(VARIANTS)}", field="variant",
                          value=variant, allowed=", ".join(VARIANTS))


# ---------------------------------------------------------------- roll angle (2.3.1-2.3.2)

def ideal_roll(speed, radius, gravity: float = 9.8):
    """Ideal roll angle of a thin-tyred machine, atan(V^2 / (g R_c)) (thesis 2.3.1).

    Parameters
    ----------
    speed : array_like
        Forward speed. [m/s]
    radius : array_like
        Turn radius of the centre of gravity, positive. [m]
    gravity : float
        [m/s^2]

    Returns
    -------
    float or ndarray
        [rad]
    """
    v = np.asarray(speed, dtype=float)
    r = np.asarray(radius, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v < 0):
        raise ValidationError("speed must be finite and not negative", field="speed")
    if np.any(~np.isfinite(r)) or np.any(r <= 0):
        raise ValidationError("turn radius must be finite and positive", field="radius")
    out = np.arctan(v ** 2 / (gravity * r))
    return float(out) if out.ndim == 0 else out


def combined_cg_offset(mass, rider_mass, rider_offset):
    """Lateral offset of the combined centre of gravity from the motorcycle's plane. [m]

    The rider's own centre moves ``rider_offset`` out of the plane (positive
    towards the inside of the turn: hanging off, Figure 28 C-D; negative: leaning
    out, 28 B); ``mass`` is motorcycle plus rider, whose centre is in the plane
    when the rider sits upright (28 A).
    """
    m = np.asarray(mass, dtype=float)
    mr = np.asarray(rider_mass, dtype=float)
    if np.any(~np.isfinite(m)) or np.any(m <= 0):
        raise ValidationError("mass must be positive", field="mass")
    if np.any(~np.isfinite(mr)) or np.any(mr < 0) or np.any(mr >= m):
        raise ValidationError("rider mass must be at least 0 and below the total mass", field="rider_mass")
    y = np.asarray(rider_offset, dtype=float)
    if np.any(~np.isfinite(y)) or np.any(np.abs(y) > 1.0):
        raise ValidationError("rider offset must be within 1 m of the motorcycle's plane", field="rider_offset")
    out = mr * y / m
    return float(out) if out.ndim == 0 else out


def roll_angle(ideal, *, cg_height, section_radius=0.0, cg_offset=0.0):
    """Motorcycle roll angle for a given ideal roll, with tyre width and rider lean.

    The resultant of weight and centrifugal force passes through the contact
    point, which moves round the toroidal tyre of cross-section radius t:

        phi = phi_i + asin(t sin(phi_i) / r) - atan2(y, h - t),  r = hypot(h - t, y)

    With y = 0 this is the thesis's phi = phi_i + asin(t sin(phi_i) / (h - t)) (2.3.1).

    Parameters
    ----------
    ideal : array_like
        Ideal roll angle phi_i, in [0, pi/2). [rad]
    cg_height : array_like
        Height h of the combined centre of gravity in the motorcycle's plane. [m]
    section_radius : array_like
        Tyre cross-section radius t, below h. [m]
    cg_offset : array_like
        Lateral offset y of the combined centre from the plane, positive inwards
        (:func:`combined_cg_offset`). [m]

    Returns
    -------
    float or ndarray
        Roll angle of the motorcycle's plane. [rad]
    """
    phi_i, h, t, y = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                           for x in (ideal, cg_height, section_radius, cg_offset)))
    if np.any(~np.isfinite(phi_i)) or np.any(phi_i < 0) or np.any(phi_i >= math.pi / 2):
        raise ValidationError("ideal roll must be between 0 and 90 degrees", field="ideal roll")
    if np.any(~np.isfinite(h)) or np.any(h <= 0):
        raise ValidationError("centre of gravity height must be positive", field="cg_height")
    if np.any(~np.isfinite(t)) or np.any(t < 0) or np.any(t >= h):
        raise ValidationError("tyre cross-section radius must be at least 0 and below the centre of "
                              "gravity height", field="section_radius")
    if np.any(~np.isfinite(y)):
        raise ValidationError("centre of gravity offset must be finite", field="cg_offset")
    arm = np.hypot(h - t, y)
    out = phi_i + np.arcsin(np.clip(t * np.sin(phi_i) / arm, -1, 1)) - np.arctan2(y, h - t)
    return float(out) if out.ndim == 0 else out
