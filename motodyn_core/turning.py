"""Steady turning (thesis section 2): the published steadyturning.m and the corrected model.

Inputs are the roll angle phi and the steering angle delta (handlebar rotation
about the steering axis), arrays that broadcast together (a 2-D grid from a
column and a row). Outputs have the broadcast shape.

``"published"`` -- :func:`turn_published`, the listing of 2.1.2 as printed, with
    delta as the input the listing calls ``l`` (MODEL.md 4).

``"corrected"`` -- :func:`turn_corrected`, docs/model/turning.md (MODEL.md 5 and its
    errata): force-per-radian tyre laws with the front camber, the exact steered geometry (the
    front contact is the lowest point of the steered, rolled front wheel), the whole machine
    (rear frame with rider and front frame at its steered centre) in all six balances, the rear
    frame's product of inertia, both wheels' full gyroscopic moments, the fork offset from the
    trail, and the rider's torque from the front assembly's balance about the steering axis.
    The sideslips (lambda_f, lambda_r) are the two unknowns left once every balance is
    substituted; they are found by Newton iterations on whole arrays.

Coordinates (Tables 7-8): origin C at the turn centre, X along the rear frame's heading, Y towards
the centre; Z_G as the thesis's Z_G = -h cos(phi) implies (z down). Inside the corrected model
vectors use rear-contact axes with z up. Positive roll and steer turn towards +Y.

Points outside the domain, or where no steady turn exists, are masked: ``valid``
is False, ``reason`` says why, and their numbers are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from ._results import array_equality
from .errors import ValidationError
from .machine import front_frame_centre, mass_properties
from .setup import Setup

__all__ = ["REASONS", "TurningResult", "turn_published", "turn_corrected", "turn", "turn_reference",
           "ideal_roll", "roll_angle", "combined_cg_offset", "VARIANTS"]

VARIANTS = ("published", "corrected")

#: Why a point is masked, indexed by ``TurningResult.status`` (0: valid). Indices are a public
#: interface (append only). 3 is the published model's; 4 is no longer produced (the corrected
#: model reports 5 where no solution is found, see docs/model/turning.md 5); 6 is the corrected
#: model's lifted wheel.
REASONS = ("",
           "roll angle must be between 0 and 90 degrees (0 is straight running: no turn)",
           "steering angle must be above 0 and within the steering lock",
           "no steady turn: the tyres' sideslips leave no positive turn radius",
           "no steady turn: the roll balance has no solution (centre of gravity past the turn centre)",
           "no steady turn found: the solver did not converge",
           "no steady turn: a wheel lifts (its load would be negative)")
_ROLL, _STEER, _RADIUS, _BALANCE, _SOLVER, _LIFT = 1, 2, 3, 4, 5, 6


@array_equality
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
        X_G, Y_G, Z_G of Table 8 (z down): the rear assembly's centre (published), the whole
        machine's with the front frame at its steered centre (corrected). [m]
    drag : ndarray [N]
    front_load, rear_load : ndarray
        N_f, N_r. [N]
    front_lateral, rear_lateral : ndarray
        F_sf, F_sr, positive towards the turn centre. [N]
    thrust : ndarray
        Driving force S that holds the speed. [N]
    normal_trail : ndarray
        Distance of the front contact from the steering axis, normal to the front wheel's
        plane's line of the axis; positive behind the axis. [m]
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
        Newton iterations used, summed over the fallback passes (0 for the closed-form
        published model).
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
    Only the rear assembly's mass enters (M_r = 217.5 kg, Table 9). g is the setup's gravity, as in the
    published acceleration model (the listing's 9.8 for the preset).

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
    g, p, E, m, h, b = v.gravity, v.wheelbase, c.caster, c.rear_mass, c.rear_cg_height, c.rear_cg_from_rear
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

def _geometry(setup: Setup, phi, delta) -> dict:
    """The steered, rolled machine at every (phi, delta) (docs/model/turning.md 2).

    Rear-frame axes with the origin at the rear contact: x along the rear frame's heading, y to
    the left (towards the turn centre), z up; the machine is rolled by phi about x, towards +y.
    The front frame is turned by delta about the steering axis, which meets the ground the
    trail a ahead of the unsteered front contact, tilted back by the caster. The front wheel is
    a thin disc; its contact point is its lowest point, put on the road (pitch is neglected).
    """
    c, p = setup.chassis, setup.vehicle.wheelbase
    mp = mass_properties(setup)
    rf, a = mp.front_wheel_radius, c.trail
    se, ce = math.sin(c.caster), math.cos(c.caster)
    sd, cd, sp, cp = np.sin(delta), np.cos(delta), np.sin(phi), np.cos(phi)

    def turned(vx, vy, vz):
        # Rodrigues' rotation by delta about s0 = (-sin eps, 0, cos eps), then the roll.
        dot = (-se * vx + ce * vz) * (1 - cd)
        ux = vx * cd - ce * vy * sd - se * dot
        uy = vy * cd + (ce * vx + se * vz) * sd
        uz = vz * cd - se * vy * sd + ce * dot
        return ux, uy * cp + uz * sp, -uy * sp + uz * cp

    nx, ny, nz = turned(0.0, 1.0, 0.0)                     # front axle
    wx, wy, _ = turned(-a, 0.0, rf)                        # wheel centre, from the axis point
    wx = wx + p + a
    cb = np.sqrt(nx * nx + ny * ny)                        # cos(beta)
    xc = wx + rf * nz * nx / cb                            # lowest point of the disc
    yc = wy + rf * nz * ny / cb
    fx, fy, fz = front_frame_centre(c, p, delta)
    return dict(phi=phi, cp=cp, kin=np.arctan2(-nx, ny), beta=np.arcsin(np.clip(-nz, -1, 1)),
                nx=nx, ny=ny, nz=nz, xc=xc, yc=yc, sx=np.full_like(phi, -se), sy=ce * sp, sz=ce * cp,
                xf=np.broadcast_to(fx, phi.shape), yf=fy * cp + fz * sp, zf=-fy * sp + fz * cp,
                yr=c.rear_cg_height * sp, zr=c.rear_cg_height * cp)


def _take(arrays: dict, idx) -> dict:
    """The per-point arrays at ``idx`` (constants as they are)."""
    if idx.size == arrays["kin"].size:
        return arrays
    return {k: v[idx] if isinstance(v, np.ndarray) else v for k, v in arrays.items()}


def _coefficients(setup: Setup, geo: dict) -> dict:
    """What the balance needs of each point's geometry, computed once per point.

    First moments of mass about the rear contact S_x, S_y, S_z (rear frame plus front frame at
    its steered centre), the products sum(m z x), sum(m z y), and the wheels' gyroscopic factors.
    """
    c, v, mp = setup.chassis, setup.vehicle, mass_properties(setup)
    g, mr, mf, m = v.gravity, c.rear_mass, c.front_mass, mp.mass
    xc, yc, kin = geo["xc"], geo["yc"], geo["kin"]
    sk, ck = np.sin(kin), np.cos(kin)
    smx = mr * c.rear_cg_from_rear + mf * geo["xf"]
    smy = mr * geo["yr"] + mf * geo["yf"]
    smz = mr * geo["zr"] + mf * geo["zf"]
    ka = 0.5 * v.air_density * v.drag_area
    return dict(
        mass=m, scale=m * g, gravity=g, drag_factor=ka,
        kin=kin, xc=xc, yc=yc, sk=sk, ck=ck, smx=smx, smy=smy, smz=smz,
        qzx=mr * geo["zr"] * c.rear_cg_from_rear + mf * geo["zf"] * geo["xf"],
        qzy=mr * geo["zr"] * geo["yr"] + mf * geo["zf"] * geo["yf"],
        crx=c.rear_wheel_inertia * geo["cp"] / mp.rear_wheel_radius,
        cfx=c.front_wheel_inertia * geo["nx"] / mp.front_wheel_radius,
        cfy=c.front_wheel_inertia * geo["ny"] / mp.front_wheel_radius,
        pxz=c.rear_product_inertia * geo["cp"], kz=ka * smz / m,
        wnum=g * (yc * smx - xc * smy), yawarm=xc * ck + yc * sk,
        camber_f=c.front_camber_stiffness * geo["beta"], camber_r=c.rear_camber_stiffness * geo["phi"])


def _state(setup: Setup, k: dict, lam_f, lam_r, full: bool = False) -> dict:
    """Everything that follows from the sideslips by the balance of the whole machine.

    The radius from the front contact's velocity (its direction is the front wheel's heading
    less lambda_f); Omega^2 and N_f from the roll and pitch balances (both linear in them);
    F_sf from the yaw balance, F_sr from the lateral force balance; with ``full`` also N_f and
    the thrust S (docs/model/turning.md 3).
    """
    m, g, ka = k["mass"], k["gravity"], k["drag_factor"]
    xc, yc, smx, smy, smz = k["xc"], k["yc"], k["smx"], k["smy"], k["smz"]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tn = np.tan(k["kin"] - lam_f)
        slr, clr = np.sin(lam_r), np.cos(lam_r)
        rcr = (xc + yc * tn) / (tn * clr + slr)
        xr, d_r = -rcr * slr, rcr * clr
        yr = -d_r
        ahead = d_r - yc                                   # front contact's forward speed / Omega
        d_f = ahead * k["ck"] + (xc + xr) * k["sk"]        # ... along the front wheel's heading
        # Roll:  Omega^2 a1 + y_c N_f = g S_y;  pitch:  Omega^2 b1 - x_c N_f = -g S_x.
        a1 = k["crx"] * d_r + k["cfy"] * d_f - yr * smz - k["qzy"]
        r2 = rcr * rcr
        b1 = xr * smz + k["qzx"] - k["kz"] * r2 - k["pxz"] - k["cfx"] * d_f
        det = -(a1 * xc + yc * b1)
        omega2 = k["wnum"] / det
        fa = ka * omega2 * r2
        fsf = -(omega2 * (yr * smx - xr * smy) + fa * smy / m) / k["yawarm"]
        fsr = -fsf * k["ck"] - omega2 * (m * yr + smy)
    st = dict(rcr=rcr, xr=xr, yr=yr, ahead=ahead, d_f=d_f, omega2=omega2, fa=fa, fsf=fsf, fsr=fsr)
    if full:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            st["nf"] = -g * (a1 * smx + b1 * smy) / det
            st["thrust"] = fsf * k["sk"] - omega2 * (m * xr + smx) + fa
    return st


def _residual(setup, k, lam_f, lam_r, full: bool = False):
    """Tyre-law residuals (K_lambda lambda + K_phi gamma - F_s) / (m g), and the state."""
    c = setup.chassis
    st = _state(setup, k, lam_f, lam_r, full)
    r1 = (c.front_cornering_stiffness * lam_f + k["camber_f"] - st["fsf"]) / k["scale"]
    r2 = (c.rear_cornering_stiffness * lam_r + k["camber_r"] - st["fsr"]) / k["scale"]
    good = (np.isfinite(r1) & np.isfinite(r2) & (st["rcr"] > 0) & (st["omega2"] > 0)
            & (st["ahead"] > 0) & (st["d_f"] > 0))
    return r1, r2, good, st


#: Residual (relative to m g) accepted where Newton stalls at rounding. [-]
_STALL = 1e-10


def _newton(setup, k, lf, lr, tol, max_iter):
    """Vectorized Newton on (lambda_f, lambda_r) from (lf, lr), finite-difference Jacobian."""
    lf, lr = lf.copy(), lr.copy()
    r1, r2, good, _ = _residual(setup, k, lf, lr)
    done = good & (np.maximum(np.abs(r1), np.abs(r2)) < tol)
    h = 1e-7
    it = 0
    for it in range(1, max_iter + 1):
        act = ~done & good
        if not act.any():
            break
        ia = np.flatnonzero(act)
        ka_, f_, r_ = _take(k, ia), lf[ia], lr[ia]
        a1, a2 = r1[ia], r2[ia]
        f1, f2, _, _ = _residual(setup, ka_, f_ + h, r_)
        g1, g2, _, _ = _residual(setup, ka_, f_, r_ + h)
        j11, j21 = (f1 - a1) / h, (f2 - a2) / h
        j12, j22 = (g1 - a1) / h, (g2 - a2) / h
        det = j11 * j22 - j12 * j21
        with np.errstate(divide="ignore", invalid="ignore"):
            df = (-a1 * j22 + a2 * j12) / det
            dr = (-a2 * j11 + a1 * j21) / det
        step = np.maximum(np.abs(df), np.abs(dr))
        shrink = np.where(step > 0.05, 0.05 / step, 1.0)
        lam = np.ones_like(df)
        n1, n2, ng, nf_, nr_ = a1.copy(), a2.copy(), np.zeros(ia.size, bool), f_.copy(), r_.copy()
        # Backtrack where the full step leaves the domain or does not reduce the residual.
        pending = np.isfinite(df) & np.isfinite(dr)
        for _ in range(12):
            if not pending.any():
                break
            ip = np.flatnonzero(pending)
            tf = f_[ip] + lam[ip] * shrink[ip] * df[ip]
            tr = r_[ip] + lam[ip] * shrink[ip] * dr[ip]
            t1, t2, tg, _ = _residual(setup, _take(ka_, ip), tf, tr)
            better = tg & (np.maximum(np.abs(t1), np.abs(t2)) <
                           (1 - 1e-4 * lam[ip]) * np.maximum(np.abs(a1[ip]), np.abs(a2[ip])) + 1e-15)
            acc = ip[better]
            n1[acc], n2[acc], ng[acc] = t1[better], t2[better], True
            nf_[acc], nr_[acc] = tf[better], tr[better]
            pending[acc] = False
            lam[ip[~better]] *= 0.5
        lf[ia], lr[ia] = nf_, nr_
        r1[ia], r2[ia] = n1, n2
        res = np.maximum(np.abs(n1), np.abs(n2))
        moved = np.maximum(np.abs(nf_ - f_), np.abs(nr_ - r_))
        # Where Omega^2 grows without bound the residual's rounding exceeds tol: accept a point
        # whose residual is below _STALL once Newton no longer moves it.
        stall = (res < _STALL) & (~ng | (moved < 1e-13))
        conv = (ng & (res < tol)) | stall
        done[ia[conv]] = True
        good[ia[~ng & ~stall]] = False
    return lf, lr, done, it


def turn_corrected(setup: Setup, roll, steer, *, tol: float = 1e-13, max_iter: int = 40) -> TurningResult:
    """The corrected steady-turning model (docs/model/turning.md), vectorized.

    Parameters
    ----------
    setup : Setup
    roll : array_like
        Roll angle phi, in (0, pi/2). [rad]
    steer : array_like
        Handlebar steering angle delta, in (0, steering lock]. [rad]
    tol : float
        Convergence bound on both tyre-law residuals, relative to m g. [-]
    max_iter : int
        Newton iterations at most. [-]

    Returns
    -------
    TurningResult
        Arrays of the broadcast shape of ``roll`` and ``steer``.

    Notes
    -----
    The whole machine (rear frame with rider, front frame at its steered centre) in a steady
    turn: weight, centrifugal force of both frames, drag at the combined centre, tyre forces at
    the steered contacts, the rear frame's product of inertia and both wheels' spin angular
    momentum turning at the yaw rate. Given the sideslips, the radius follows from the
    kinematics and Omega^2, N_f, F_sf, F_sr, S and N_r from the six balances (roll and pitch
    are linear in Omega^2 and N_f); Newton solves the two tyre laws F_sf = K_lf lambda_f +
    K_phif beta, F_sr = K_lr lambda_r + K_phir phi, from zero sideslip; where that fails, from
    the 56 starts of ``_STARTS`` and then (on grids) from every converged neighbour. A solution
    with a negative wheel load is masked ("a wheel lifts"); where none is found, "no steady turn
    found". docs/model/turning.md gives the equations and the masking.
    """
    phi_in, delta_in, phi, delta, ok, status = _inputs(setup, roll, steer)
    shape = phi.shape
    phi, delta = phi.ravel(), delta.ravel()
    okf, statusf = ok.ravel().copy(), status.ravel().copy()
    geo = _geometry(setup, phi, delta)
    k = _coefficients(setup, geo)
    zero = np.zeros_like(phi)
    lf, lr, done, iters = _newton(setup, k, zero, zero, tol, max_iter)
    grid = phi.size > 1
    if grid and (okf & ~done).any():
        lf, lr, done, more = _from_neighbours(setup, k, lf, lr, done, okf, shape, tol, max_iter)
        iters += more
    for _ in range(4):
        # Multi-start where a solution is likeliest missed: every point of a single-point call,
        # on grids the unsolved points next to a solved one (deep inside a region without a
        # steady turn every start fails, at a cost of 56 Newton runs each).
        retry = okf & ~done & (_next_to(done.reshape(shape)).ravel() if grid else True)
        if not retry.any():
            break
        ir = np.flatnonzero(retry)
        lf[ir], lr[ir], gained, more = _multistart(setup, _take(k, ir), tol, min(max_iter, 15))
        done[ir] = gained
        iters += more
        if not gained.any() or not grid:
            break
        lf, lr, done, more = _from_neighbours(setup, k, lf, lr, done, okf, shape, tol, max_iter)
        iters += more
    _, _, good, st = _residual(setup, k, lf, lr, full=True)
    statusf[okf & ~(done & good)] = _SOLVER
    rear_load = k["scale"] - st["nf"]
    lifts = okf & done & good & ~((st["nf"] >= 0) & (rear_load >= 0))
    statusf[lifts] = _LIFT
    okf &= statusf == 0
    vals = _outputs(setup, geo, k, lf, lr, st)
    vals = {name: np.asarray(x).reshape(shape) for name, x in vals.items()}
    return _finish("corrected", phi_in, delta_in, okf.reshape(shape), statusf.reshape(shape), vals, iters)


#: Newton's starting sideslips (lambda_f, lambda_r) where the start from zero fails. [rad]
_STARTS = np.array([(0.15 * i, 0.15 * j) for j in range(1, 9) for i in range(-6, 7, 2)])


def _multistart(setup, k, tol, max_iter):
    """Newton from every start in :data:`_STARTS`; of the solutions, the smallest sideslips."""
    n, ns = k["kin"].size, len(_STARTS)
    idx = np.repeat(np.arange(n), ns)
    lf0 = np.tile(_STARTS[:, 0], n)
    lr0 = np.tile(_STARTS[:, 1], n)
    f, r, d, it = _newton(setup, _take(k, idx), lf0, lr0, tol, max_iter)
    size = np.where(d, np.maximum(np.abs(f), np.abs(r)), np.inf).reshape(n, ns)
    best = np.argmin(size, axis=1)
    pick = np.arange(n) * ns + best
    return f[pick], r[pick], np.isfinite(size[np.arange(n), best]), it


def _next_to(mask):
    """True where a neighbour along any axis of the grid is True."""
    out = np.zeros(mask.shape, bool)
    for axis in range(mask.ndim):
        for step in (1, -1):
            shifted = np.roll(mask, step, axis)
            edge = [slice(None)] * mask.ndim
            edge[axis] = 0 if step == 1 else -1
            shifted[tuple(edge)] = False
            out |= shifted
    return out


def _from_neighbours(setup, k, lf, lr, done, todo, shape, tol, max_iter):
    """Newton from each converged neighbour in the grid, until no point gains a solution.

    ``todo`` marks the points still to solve; a point is tried once from each side's neighbour
    (the neighbour's solution no longer changes once found).
    """
    lf, lr, done = lf.reshape(shape).copy(), lr.reshape(shape).copy(), done.reshape(shape).copy()
    todo = todo.reshape(shape) & ~done
    tried = {}
    iters = 0
    for _ in range(max(shape, default=0)):
        gained = False
        for axis in range(len(shape)):
            for step in (1, -1):
                src_done = np.roll(done, step, axis)
                edge = [slice(None)] * len(shape)
                edge[axis] = 0 if step == 1 else -1
                src_done[tuple(edge)] = False
                seen = tried.setdefault((axis, step), np.zeros(shape, bool))
                cand = todo & ~done & src_done & ~seen
                if not cand.any():
                    continue
                seen |= cand
                ic = np.flatnonzero(cand)
                f0 = np.roll(lf, step, axis).ravel()[ic]
                r0 = np.roll(lr, step, axis).ravel()[ic]
                f, r, d, it = _newton(setup, _take(k, ic), f0, r0, tol, max_iter)
                iters += it
                lf.ravel()[ic[d]], lr.ravel()[ic[d]], done.ravel()[ic[d]] = f[d], r[d], True
                gained |= bool(d.any())
        if not gained:
            break
    return lf.ravel(), lr.ravel(), done.ravel(), iters


def _outputs(setup, geo, k, lf, lr, st) -> dict:
    """Loads, thrust and the steering balance from a solved state (docs/model/turning.md 4)."""
    c, v, mp = setup.chassis, setup.vehicle, mass_properties(setup)
    g, p, m = v.gravity, v.wheelbase, mp.mass
    kin, beta = geo["kin"], geo["beta"]
    sx, sy, sz, nx, ny = geo["sx"], geo["sy"], geo["sz"], geo["nx"], geo["ny"]
    with np.errstate(invalid="ignore", over="ignore"):
        omega2 = st["omega2"]
        omega = np.sqrt(omega2)
        nf, fsf = st["nf"], st["fsf"]
        # Moments about the steering axis (unit s, through the point on the ground a ahead of the
        # unsteered front contact) of the forces on the front assembly; the rider's torque
        # balances them: T = s . dH/dt - s . M.
        cx, cy = geo["xc"] - p - c.trail, geo["yc"]
        fx, fy, fz = -fsf * np.sin(kin), fsf * np.cos(kin), nf
        tyre = -(sx * (cy * fz) + sy * (-cx * fz) + sz * (cx * fy - cy * fx))
        gx, gy, gz = geo["xf"] - p - c.trail, geo["yf"], geo["zf"]
        wgt = c.front_mass * g
        weight = -(sx * gy - sy * gx) * -wgt
        qx = c.front_mass * omega2 * (st["xr"] + geo["xf"])
        qy = c.front_mass * omega2 * (st["yr"] + geo["yf"])
        centrifugal = -(sx * (-gz * qy) + sy * (gz * qx) + sz * (gx * qy - gy * qx))
        gyro = omega2 * c.front_wheel_inertia * st["d_f"] / mp.front_wheel_radius * (-sx * ny + sy * nx)
        # Normal trail: the contact's distance from the steering axis, normal to the wheel plane's
        # line of the axis, positive behind it ((c x s) . n).
        an = (cy * sz) * nx + (-cx * sz) * ny + (cx * sy - cy * sx) * geo["nz"]
    return dict(front_sideslip=lf, rear_sideslip=lr, kinematic_steer=kin, effective_steer=kin - lf + lr,
                radius=st["rcr"], speed=omega * st["rcr"], yaw_rate=omega, cg_x=st["xr"] + k["smx"] / m,
                cg_y=st["yr"] + k["smy"] / m, cg_z=-k["smz"] / m, drag=st["fa"], front_load=nf,
                rear_load=m * g - nf, front_lateral=fsf, rear_lateral=st["fsr"], thrust=st["thrust"],
                normal_trail=an, front_camber=beta, torque=tyre + gyro + weight + centrifugal,
                torque_tyre=tyre, torque_gyro=gyro, torque_weight=weight, torque_centrifugal=centrifugal)


def turn_reference(setup: Setup, roll: float, steer: float) -> TurningResult:
    """The corrected model solved point by point with :func:`scipy.optimize.root`.

    Slow; it exists to benchmark :func:`turn_corrected` (the tests check the model against a
    balance and a solve of their own).

    Parameters
    ----------
    setup : Setup
    roll : float
        Roll angle phi. [rad]
    steer : float
        Steering angle delta. [rad]
    """
    from scipy.optimize import root

    phi = np.array([float(roll)])
    delta = np.array([float(steer)])
    geo = _geometry(setup, phi, delta)
    k = _coefficients(setup, geo)

    def fun(x):
        r1, r2, _, _ = _residual(setup, k, np.array([x[0]]), np.array([x[1]]))
        return [r1[0], r2[0]]

    sol = root(fun, [0.0, 0.0], method="hybr", options={"xtol": 1e-13})
    lf, lr = np.array([sol.x[0]]), np.array([sol.x[1]])
    r1, r2, good, st = _residual(setup, k, lf, lr, full=True)
    # hybr may report a stall at an xtol it cannot reach although the residual vanished.
    ok = np.array(bool(good[0] and max(abs(r1[0]), abs(r2[0])) < 1e-11))
    status = np.array(0 if ok else _SOLVER, dtype=np.int8)
    vals = {k: x[0] for k, x in _outputs(setup, geo, k, lf, lr, st).items()}
    return _finish("corrected", np.asarray(float(roll)), np.asarray(float(steer)), ok, status, vals,
                   int(sol.nfev))


def turn(setup: Setup, roll, steer, variant: str) -> TurningResult:
    """Either variant, checked by name so the two cannot be mixed silently.

    Parameters
    ----------
    setup : Setup
    roll : array_like
        Roll angle phi. [rad]
    steer : array_like
        Steering angle delta. [rad]
    variant : str
        ``"published"`` (:func:`turn_published`) or ``"corrected"`` (:func:`turn_corrected`).
    """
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

    Parameters
    ----------
    mass : array_like
        Motorcycle with rider. [kg]
    rider_mass : array_like
        The rider alone, below ``mass``. [kg]
    rider_offset : array_like
        The rider's centre out of the plane, positive inwards, within 1 m. [m]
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
