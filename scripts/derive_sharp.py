"""Derive Sharp's 1971 motorcycle model ("model 1") with Kane's method and write its numpy code.

Development only (sympy is not a runtime dependency). Run from the repository root:

    python scripts/derive_sharp.py            # writes motodyn_core/_sharp_generated.py
    python scripts/derive_sharp.py --check    # exits 1 if the committed file differs

The model (docs/model/motorcycle.md): a rear frame (with rigid rider) and a front frame
(steering assembly) joined at an inclined steering axis, thin wheels whose spin inertias
turn at u/R (the engine flywheel lumped into the rear), constant forward speed u of the
rear contact along the rear frame's heading. Axes x forward, y right, z down (as
Sharp 1971 and Meijaard et al. 2007). Generalized coordinates: yaw psi (ignorable),
roll phi, steer delta; generalized speeds: lateral velocity v of the rear contact, yaw
rate r, roll rate p, steer rate. The tyres' side forces Y_f, Y_r act at the contact
points perpendicular to each wheel's ground line and obey
(sigma / u) dY/dt + Y = C_alpha alpha + C_gamma gamma. Pitch is not a degree of freedom:
the static normal loads act at the contact points, which is exact to first order
(the pitch angle is second order in roll and steer). The equations are linearised about
straight running at speed u; the result is E dx/dt = F(u) x + G T with
x = [v, r, p, phi, steer rate, delta, Y_f, Y_r] and T the rider's steering torque.
"""

from __future__ import annotations

import argparse
import pathlib
import textwrap
import sys

import sympy as sm
import sympy.physics.mechanics as me

ROOT = pathlib.Path(__file__).resolve().parents[1]
TARGET = ROOT / "motodyn_core" / "_sharp_generated.py"

#: Parameter names, in the order of motodyn_core.sharp.SharpParameters' fields.
PARAMETERS = ("rear_mass", "front_mass", "rear_roll_inertia", "rear_yaw_inertia",
              "rear_product_inertia", "front_roll_inertia", "front_yaw_inertia",
              "rear_cg_x", "rear_cg_height", "front_cg_x", "front_cg_height",
              "wheelbase", "trail", "caster", "front_wheel_radius", "rear_wheel_radius",
              "front_wheel_inertia", "rear_wheel_inertia",
              "front_cornering_stiffness", "front_camber_stiffness",
              "rear_cornering_stiffness", "rear_camber_stiffness",
              "front_relaxation_length", "rear_relaxation_length",
              "steering_damping", "gravity")

STATES = ("lateral_velocity", "yaw_rate", "roll_rate", "roll", "steer_rate", "steer",
          "front_side_force", "rear_side_force")


def derive():
    """Linearised equations of motion.

    Returns
    -------
    E, F, G : sympy.Matrix
        8x8, 8x8 and 8x1 matrices of E dx/dt = F x + G T, in the symbols of
        ``PARAMETERS`` and the speed ``u``.
    symbols : dict
        Parameter name -> sympy symbol, plus ``"speed"``.
    """
    P = {name: sm.Symbol(name, real=True) for name in PARAMETERS}
    u0 = sm.Symbol("speed", positive=True)
    Mr, Mf = P["rear_mass"], P["front_mass"]
    Irx, Irz, Crxz = P["rear_roll_inertia"], P["rear_yaw_inertia"], P["rear_product_inertia"]
    Ifx, Ifz = P["front_roll_inertia"], P["front_yaw_inertia"]
    b, h, xf, hf = P["rear_cg_x"], P["rear_cg_height"], P["front_cg_x"], P["front_cg_height"]
    w, t, eps = P["wheelbase"], P["trail"], P["caster"]
    Rf, Rr, ify, iry = (P["front_wheel_radius"], P["rear_wheel_radius"],
                        P["front_wheel_inertia"], P["rear_wheel_inertia"])
    Cf1, Cf2, Cr1, Cr2 = (P["front_cornering_stiffness"], P["front_camber_stiffness"],
                          P["rear_cornering_stiffness"], P["rear_camber_stiffness"])
    K, g = P["steering_damping"], P["gravity"]
    # Pitch inertias of the frames: they must drop out of the linear equations (checked below).
    Iry_frame, Ify_frame = sm.symbols("Iry_frame Ify_frame", real=True)

    psi, phi, delta = me.dynamicsymbols("psi phi delta")
    v, r, p, dd = me.dynamicsymbols("v r p dd")
    Yf, Yr, T = me.dynamicsymbols("Yf Yr T")

    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [psi, N.z])          # yaw
    B = A.orientnew("B", "Axis", [phi, A.x])          # rear frame: roll about the ground line
    S = B.orientnew("S", "Axis", [eps, B.y])          # steering axis S.z, pointing down-forward
    F = S.orientnew("F", "Axis", [delta, S.z])        # front frame, steered
    A.set_ang_vel(N, r * N.z)
    B.set_ang_vel(A, p * A.x)
    F.set_ang_vel(S, dd * S.z)
    # Wheels spin at u/R about their axles; rolling forward with y right is a negative rotation.
    Wr = me.ReferenceFrame("Wr")
    Wr.set_ang_vel(B, -u0 / Rr * B.y)
    Wf = me.ReferenceFrame("Wf")
    Wf.set_ang_vel(F, -u0 / Rf * F.y)

    O = me.Point("O")                                  # rear contact: fixed under roll (thin wheel)
    O.set_vel(N, u0 * A.x + v * A.y)
    Gr = O.locatenew("Gr", b * B.x - h * B.z)
    Gr.v2pt_theory(O, N, B)
    Cr = O.locatenew("Cr", -Rr * B.z)                  # rear wheel centre
    Cr.v2pt_theory(O, N, B)
    Ax = O.locatenew("Ax", (w + t) * B.x)              # foot of the steering axis (zero roll)
    Ax.v2pt_theory(O, N, B)

    def in_front(x, z):
        """A point fixed in the front frame, at (x, 0, z) of the rear frame when delta = 0."""
        rel = (x - w - t) * B.x + z * B.z
        return Ax.locatenew("_", sm.trigsimp(rel.dot(S.x)) * F.x + sm.trigsimp(rel.dot(S.z)) * F.z)

    Gf = in_front(xf, -hf)
    Gf.v2pt_theory(Ax, N, F)
    Cf = in_front(w, -Rf)                              # front wheel centre
    Cf.v2pt_theory(Ax, N, F)
    # Front contact: the lowest point of the thin front wheel, as a point of the front frame.
    down = N.z - N.z.dot(F.y) * F.y
    down_len = sm.sqrt(1 - N.z.dot(F.y) ** 2)
    Pf = Cf.locatenew("Pf", Rf * down / down_len)
    Pf.v2pt_theory(Cf, N, F)

    heading_f = (F.y.cross(N.z)) / down_len           # front wheel's ground line
    lateral_f = N.z.cross(heading_f)
    heading_r, lateral_r = A.x, A.y

    rear = me.RigidBody("rear", Gr, B, Mr,
                        (me.inertia(B, Irx, Iry_frame, Irz, 0, 0, -Crxz), Gr))
    front = me.RigidBody("front", Gf, F, Mf, (me.inertia(F, Ifx, Ify_frame, Ifz), Gf))
    wheel_r = me.RigidBody("wheel_r", Cr, Wr, 0, (iry * me.outer(B.y, B.y), Cr))
    wheel_f = me.RigidBody("wheel_f", Cf, Wf, 0, (ify * me.outer(F.y, F.y), Cf))

    normal_f = g * (Mr * b + Mf * xf) / w             # static front load [N], upwards
    loads = [
        (Gr, Mr * g * N.z),
        (Gf, Mf * g * N.z),
        (Pf, -normal_f * N.z + Yf * lateral_f),
        (O, Yr * lateral_r),
        (F, (T - K * dd) * S.z),
        (B, -(T - K * dd) * S.z),
    ]
    kane = me.KanesMethod(N, q_ind=[psi, phi, delta], u_ind=[v, r, p, dd],
                          kd_eqs=[psi.diff() - r, phi.diff() - p, delta.diff() - dd])
    fr, frstar = kane.kanes_equations([rear, front, wheel_r, wheel_f], loads)

    # Slip and camber angles of each tyre (Sharp: side force along the ground, normal to the wheel).
    vf = Pf.vel(N)
    alpha_f = -vf.dot(lateral_f) / vf.dot(heading_f)
    gamma_f = sm.asin(F.y.dot(N.z))
    vr = O.vel(N)
    alpha_r = -vr.dot(lateral_r) / vr.dot(heading_r)
    gamma_r = sm.asin(B.y.dot(N.z))

    qs = [phi, delta]
    us = [v, r, p, dd]
    udots = [x.diff() for x in us]
    # Plain symbols for the time functions (derivatives first: xreplace matches top-down).
    plain = {x: sm.Symbol(f"_{i}")
             for i, x in enumerate(udots + [psi, phi, delta, v, r, p, dd, Yf, Yr, T])}
    zero = {s: 0 for s in plain.values()}

    sin2, one_minus_cos2 = sm.sin(eps) ** 2, 1 - sm.cos(eps) ** 2

    def canonical(expr):
        """Expanded, with sin^2(eps) written as 1 - cos^2(eps): a cheap normal form."""
        return sm.expand(sm.expand(expr).subs(sin2, one_minus_cos2))

    def lin(expr, wrt):
        """First-order coefficients of expr in the variables wrt, at straight running."""
        e = expr.xreplace(plain)
        return [canonical(sm.diff(e, plain[x]).xreplace(zero)) for x in wrt]

    # fr + frstar = 0, linear: -d/d(udot) udot = d/dx x + d/dT T, i.e. E x' = F x + G T.
    kdmap = {psi.diff(): r, phi.diff(): p, delta.diff(): dd}
    dyn = (fr + frstar).subs(kdmap)
    E = sm.zeros(8, 8)
    Fm = sm.zeros(8, 8)
    G = sm.zeros(8, 1)
    col = {v: 0, r: 1, p: 2, phi: 3, dd: 4, delta: 5, Yf: 6, Yr: 7}
    for ex, row in zip(dyn, (0, 1, 2, 4)):
        for x, c in zip(us, lin(ex, udots)):
            E[row, col[x]] = -c
        for x, c in zip(qs + us + [Yf, Yr], lin(ex, qs + us + [Yf, Yr])):
            Fm[row, col[x]] = c
        G[row, 0] = lin(ex, [T])[0]
    # psi does not enter (checked), the kinematics: phi' = p, delta' = steer rate.
    for row, src in ((3, 2), (5, 4)):
        E[row, row] = 1
        Fm[row, src] = 1
    # Tyres: (sigma/u) Y' + Y = C_alpha alpha + C_gamma gamma.
    tyres = ((6, P["front_relaxation_length"], Cf1, Cf2, alpha_f, gamma_f),
             (7, P["rear_relaxation_length"], Cr1, Cr2, alpha_r, gamma_r))
    for row, sigma, c1, c2, al, ga in tyres:
        # Written as Y' = (u / sigma) (C_alpha alpha + C_gamma gamma - Y), so that E is free of u.
        E[row, row] = 1
        Fm[row, row] = -u0 / sigma
        drive = c1 * al + c2 * ga
        for x, c in zip(qs + us, lin(drive, qs + us)):
            Fm[row, col[x]] += canonical(c * u0 / sigma)
    for ex in dyn:
        if lin(ex, [psi])[0] != 0:
            raise AssertionError("yaw angle appears in the linear equations")
    for m in (E, Fm, G):
        if m.free_symbols & {Iry_frame, Ify_frame}:
            raise AssertionError("a frame's pitch inertia appears in the linear equations")
    return E, Fm, G, {**P, "speed": u0}


HEADER = '''"""Sharp 1971 motorcycle, linearised: generated code, do not edit.

Generated by ``python scripts/derive_sharp.py`` (Kane's method in sympy.physics.mechanics;
docs/model/motorcycle.md). ``descriptor(params, speed)`` returns E, F, G of
E dx/dt = F x + G T with x = STATES and T the steering torque [N m].
"""

import numpy as np

STATES = {states}
PARAMETERS = {parameters}


def descriptor(params, speed):
    """E (8, 8), F (n, 8, 8) and G (8, 1) at the speeds ``speed`` (1-D array, [m/s]).

    ``params`` has an attribute per name in PARAMETERS (SI units). E and G do not depend on
    the speed.
    """
    u = np.asarray(speed, dtype=float)
    n = u.shape[0]
'''


def _tuple_text(names, indent: int) -> str:
    """A tuple of strings as Python source, wrapped at 100 columns after ``indent`` columns."""
    body = textwrap.fill(", ".join(repr(n) for n in names), width=99 - indent,
                         break_long_words=False, break_on_hyphens=False)
    return "(" + body.replace("\n", "\n" + " " * (indent + 1)) + ")"


def generate(E, Fm, G, syms) -> str:
    """The text of motodyn_core/_sharp_generated.py."""
    u0 = syms["speed"]
    if any(u0 in m.free_symbols for m in (E, G)):
        raise AssertionError("E or G depends on the speed")
    entries = []
    for name, m in (("E", E), ("F", Fm), ("G", G)):
        for i in range(m.rows):
            for j in range(m.cols):
                if m[i, j] != 0:
                    entries.append((name, i, j, m[i, j]))
    subs, reduced = sm.cse([e for *_, e in entries], symbols=sm.numbered_symbols("x"))
    printer = sm.printing.numpy.NumPyPrinter({"fully_qualified_modules": True})
    lines = [HEADER.format(states=_tuple_text(STATES, 9), parameters=_tuple_text(PARAMETERS, 13))]
    used = set().union(*(e.free_symbols for *_, e in entries)) | set().union(
        *(e.free_symbols for _, e in subs))
    for name in PARAMETERS:
        if syms[name] in used:
            lines.append(f"    {name} = float(params.{name})\n")
    for s, e in subs:
        lines.append(f"    {s} = {printer.doprint(e)}\n")
    lines.append("    E = np.zeros((8, 8))\n    F = np.zeros((n, 8, 8))\n"
                 "    G = np.zeros((8, 1))\n")
    for (name, i, j, _), e in zip(entries, reduced):
        index = f"[:, {i}, {j}]" if name == "F" else f"[{i}, {j}]"
        lines.append(f"    {name}{index} = {printer.doprint(e)}\n")
    lines.append("    return E, F, G\n")
    text = "".join(lines).replace("numpy.", "np.")
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed file")
    args = ap.parse_args(argv)
    text = generate(*derive())
    if args.check:
        same = TARGET.read_text() == text
        print("up to date" if same else f"{TARGET} differs from a fresh derivation")
        return 0 if same else 1
    TARGET.write_text(text)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
