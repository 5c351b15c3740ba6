"""The corrected steady turn against a 3-D balance of its own (issue 14, sections 2 and 6).

Nothing here comes from ``motodyn_core.turning`` but the results under test: the machine is
rebuilt point by point with rotation matrices (steer about the steering axis, then roll about the
rear contact line), the front contact is found as the lowest point of the thin-disc front wheel,
and the six balances of forces and moments of the whole machine (docs/model/turning.md 3) are
summed as vectors: weight and centrifugal force of the rear and front frames at their centres,
drag at the combined centre, tyre forces at the contacts, the rear frame's product of inertia,
and both wheels' spin angular momentum turning at the yaw rate. A second, independent solve
(scipy.optimize.least_squares on nine unknowns and nine raw equations) is the reference solve.

Tolerances: the solver stops when both tyre-law residuals are below 1e-13 m g; the balance is
evaluated in double precision on quantities of order m g = 2435 N and m g p = 3443 N m, so
1e-9 of those (2.4 uN, 3.4 uN m) is solver precision with a wide margin for rounding, and six
orders of magnitude below the defects it must find (tens of N m).
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst
from scipy.optimize import least_squares

from motodyn_core import ducati_848
from motodyn_core.tyre import parse_tyre_code
from motodyn_core.turning import turn_corrected

S = ducati_848()
Z = np.array([0.0, 0.0, 1.0])


def rot(axis, angle):
    """Rotation matrix by ``angle`` about the unit vector ``axis`` (right hand)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


class Machine:
    """The machine of a setup at roll ``phi`` and steer ``delta``, in rear-contact axes.

    x forward along the rear frame, y left (towards the turn centre), z up; origin the rear
    contact point. Positions are of the rolled, steered machine; the wheels are thin discs.
    """

    def __init__(self, setup, phi, delta):
        c, v = setup.chassis, setup.vehicle
        self.c, self.v = c, v
        self.rf = parse_tyre_code(setup.tyres.front).radius
        self.rr = parse_tyre_code(setup.tyres.rear).radius
        self.phi = phi
        roll = rot(np.array([1.0, 0.0, 0.0]), -phi)          # leans the top towards +y
        axis0 = np.array([-math.sin(c.caster), 0.0, math.cos(c.caster)])
        steer = rot(axis0, delta)
        foot = np.array([v.wheelbase + c.trail, 0.0, 0.0])   # steering axis meets the ground
        self.axis, self.foot = roll @ axis0, roll @ foot

        def front(point):
            return roll @ (foot + steer @ (np.asarray(point) - foot))

        self.wheel_centre = front([v.wheelbase, 0.0, self.rf])
        self.front_axle = roll @ steer @ np.array([0.0, 1.0, 0.0])
        self.rear_axle = roll @ np.array([0.0, 1.0, 0.0])
        # Front frame centre: e ahead of the steering axis (normal to it) at the axis point h_f high.
        on_axis = foot + axis0 * (c.front_cg_height / math.cos(c.caster))
        ahead = np.array([math.cos(c.caster), 0.0, math.sin(c.caster)])
        self.front_centre = front(on_axis + c.front_cg_offset * ahead)
        self.rear_centre = roll @ np.array([c.rear_cg_from_rear, 0.0, c.rear_cg_height])
        m = c.rear_mass + c.front_mass
        self.mass = m
        self.centre = (c.rear_mass * self.rear_centre + c.front_mass * self.front_centre) / m
        # Lowest point of the front disc: from the centre, down within the wheel plane.
        n = self.front_axle
        down = -(Z - (Z @ n) * n)
        low = self.wheel_centre + self.rf * down / np.linalg.norm(down)
        self.front_contact = np.array([low[0], low[1], 0.0])
        heading = np.cross(n, Z)
        self.front_heading = heading / np.linalg.norm(heading)
        self.front_side = np.cross(Z, self.front_heading)
        self.camber = math.asin(-n[2])
        self.kinematic_steer = math.atan2(self.front_heading[1], self.front_heading[0])


def balance(setup, phi, delta, lam_f, lam_r, radius, omega, n_f, n_r, f_sf, f_sr, thrust):
    """Residual forces [N], moments about the rear contact [N m], tyre laws [N], kinematics [rad].

    Returns a dict: force_x/y/z, roll, pitch, yaw, tyre_f, tyre_r, front_slip (the front contact's
    velocity direction against its heading, less lambda_f).
    """
    mc = Machine(setup, phi, delta)
    c, v, g = mc.c, mc.v, setup.vehicle.gravity
    w = np.array([0.0, 0.0, omega])
    rear = radius * np.array([-math.sin(lam_r), -math.cos(lam_r), 0.0])   # from the turn centre

    def centrifugal(mass, point):          # d'Alembert force of a point mass turning about C
        r = rear + point
        return mass * omega ** 2 * np.array([r[0], r[1], 0.0])

    v_rear = np.cross(w, rear)
    v_front = np.cross(w, rear + mc.front_contact)
    speed = np.linalg.norm(v_rear)
    drag = 0.5 * v.air_density * v.drag_area * speed ** 2
    forces = [  # (force, point of application relative to the rear contact)
        (np.array([0, 0, -c.rear_mass * g]), mc.rear_centre),
        (np.array([0, 0, -c.front_mass * g]), mc.front_centre),
        (centrifugal(c.rear_mass, mc.rear_centre), mc.rear_centre),
        (centrifugal(c.front_mass, mc.front_centre), mc.front_centre),
        (np.array([-drag, 0.0, 0.0]), mc.centre),
        (np.array([thrust, f_sr, n_r]), np.zeros(3)),
        (f_sf * mc.front_side + n_f * Z, mc.front_contact),
    ]
    total_f = sum(f for f, _ in forces)
    total_m = sum(np.cross(r, f) for f, r in forces)
    # Rear frame's product of inertia (z down, Sharp 1971): tensor entry J_xz = +I_xz in z-up axes.
    j = np.zeros((3, 3))
    j[0, 2] = j[2, 0] = c.rear_product_inertia
    roll = rot(np.array([1.0, 0.0, 0.0]), -phi)
    jw = roll @ j @ roll.T
    total_m = total_m - np.cross(w, jw @ w)
    # Wheels spin at their free-rolling rate: contact speed along the heading over the radius.
    spin_r = (v_rear @ np.array([1.0, 0.0, 0.0])) / mc.rr
    spin_f = (v_front @ mc.front_heading) / mc.rf
    h = c.rear_wheel_inertia * spin_r * mc.rear_axle + c.front_wheel_inertia * spin_f * mc.front_axle
    total_m = total_m - np.cross(w, h)
    slip = mc.kinematic_steer - math.atan2(v_front[1], v_front[0])
    return dict(force_x=total_f[0], force_y=total_f[1], force_z=total_f[2],
                roll=total_m[0], pitch=total_m[1], yaw=total_m[2],
                tyre_f=c.front_cornering_stiffness * lam_f + c.front_camber_stiffness * mc.camber - f_sf,
                tyre_r=c.rear_cornering_stiffness * lam_r + c.rear_camber_stiffness * phi - f_sr,
                front_slip=slip - lam_f)


def result_balance(setup, r):
    """:func:`balance` of one valid point of a TurningResult."""
    return balance(setup, float(r.roll), float(r.steer), float(r.front_sideslip), float(r.rear_sideslip),
                   float(r.radius), float(r.yaw_rate), float(r.front_load), float(r.rear_load),
                   float(r.front_lateral), float(r.rear_lateral), float(r.thrust))


def assert_closed(setup, r):
    m = setup.chassis.rear_mass + setup.chassis.front_mass
    mg, mgp = m * setup.vehicle.gravity, m * setup.vehicle.gravity * setup.vehicle.wheelbase
    res = result_balance(setup, r)
    for k in ("force_x", "force_y", "force_z", "tyre_f", "tyre_r"):
        assert abs(res[k]) < 1e-9 * mg, (k, res[k])
    for k in ("roll", "pitch", "yaw"):
        assert abs(res[k]) < 1e-9 * mgp, (k, res[k])
    assert abs(res["front_slip"]) < 1e-10, res["front_slip"]
    # Speed is the rear contact's, the radius the rear contact's distance from the centre.
    assert r.speed == pytest.approx(r.yaw_rate * r.radius, rel=1e-12)


@pytest.mark.parametrize("roll_deg, steer_deg", [(30, 1), (30, 5), (30, 12.5), (45, 3), (60, 25), (10, 0.5)])
def test_balance_closes_at_the_defaults(roll_deg, steer_deg):
    r = turn_corrected(S, math.radians(roll_deg), math.radians(steer_deg))
    assert r.valid, r.reason
    assert_closed(S, r)


def test_front_contact_is_the_steered_one():
    # The machine of this file puts the steered contact 16 mm from the unsteered one at 5 degrees
    # of steer and 30 of roll, 41 mm at 12.5 degrees; the model's yaw balance uses the same point.
    for steer, off in ((5, 0.016), (12.5, 0.041)):
        mc = Machine(S, math.radians(30), math.radians(steer))
        moved = np.hypot(mc.front_contact[0] - S.vehicle.wheelbase, mc.front_contact[1])
        assert moved == pytest.approx(off, abs=0.001)
        r = turn_corrected(S, math.radians(30), math.radians(steer))
        assert_closed(S, r)


def random_setup(draw_values):
    c, v = S.chassis, S.vehicle
    (k, caster, trail, e, hf, mf, mr, br, hr, iwf, iwr, ixz, klf, kpf, klr, kpr, g, cda) = draw_values
    chassis = dataclasses.replace(
        c, caster=math.radians(caster), trail=trail, front_cg_offset=e, front_cg_height=hf, front_mass=mf,
        rear_mass=mr, rear_cg_from_rear=br, rear_cg_height=hr, front_wheel_inertia=iwf,
        rear_wheel_inertia=iwr, rear_product_inertia=ixz, front_cornering_stiffness=klf,
        front_camber_stiffness=kpf, rear_cornering_stiffness=klr, rear_camber_stiffness=kpr)
    vehicle = dataclasses.replace(v, wheelbase=k, gravity=g, drag_area=cda)
    return dataclasses.replace(S, chassis=chassis, vehicle=vehicle)


SETUPS = hst.tuples(
    hst.floats(1.2, 1.7), hst.floats(15, 35), hst.floats(0.05, 0.15), hst.floats(-0.05, 0.08),
    hst.floats(0.3, 0.7), hst.floats(15, 45), hst.floats(150, 300), hst.floats(0.4, 0.7),
    hst.floats(0.45, 0.75), hst.floats(0.3, 1.5), hst.floats(0.5, 2.0), hst.floats(-5, 5),
    hst.floats(5000, 20000), hst.floats(300, 2000), hst.floats(8000, 25000), hst.floats(500, 3000),
    hst.floats(9.0, 10.5), hst.floats(0.2, 0.6))


@settings(max_examples=40, deadline=None)
@given(SETUPS, hst.floats(5, 60), hst.floats(0.5, 25))
def test_balance_closes_on_random_setups(values, roll_deg, steer_deg):
    s = random_setup(values)
    r = turn_corrected(s, math.radians(roll_deg), math.radians(steer_deg))
    if r.valid:
        assert_closed(s, r)
        assert r.front_load >= 0 and r.rear_load >= 0


def reference_solve(setup, phi, delta, guess):
    """Nine unknowns, nine raw equations of :func:`balance`, by scipy.optimize.least_squares."""
    m = setup.chassis.rear_mass + setup.chassis.front_mass
    mg, p = m * setup.vehicle.gravity, setup.vehicle.wheelbase

    def fun(x):
        lf, lr, rad, om, nf, nr, fsf, fsr, s = x
        b = balance(setup, phi, delta, lf, lr, rad, om, nf * mg, nr * mg, fsf * mg, fsr * mg, s * mg)
        return [b["force_x"] / mg, b["force_y"] / mg, b["force_z"] / mg, b["roll"] / (mg * p),
                b["pitch"] / (mg * p), b["yaw"] / (mg * p), b["tyre_f"] / mg, b["tyre_r"] / mg,
                b["front_slip"]]

    sol = least_squares(fun, guess, xtol=1e-15, ftol=1e-15, gtol=1e-15, method="lm")
    return sol.x, max(abs(np.asarray(sol.fun)))


def independent_guess(setup, phi, delta):
    """A point-mass start: no sideslip, the kinematic radius, V^2 = g R tan(phi), static loads."""
    mc = Machine(setup, phi, delta)
    g, p = setup.vehicle.gravity, setup.vehicle.wheelbase
    rad = p / math.tan(mc.kinematic_steer)
    om = math.sqrt(g * math.tan(phi) / rad)
    nf = mc.centre[0] / p
    side = math.tan(phi)
    return [0.0, 0.0, rad, om, nf, 1 - nf, side * nf, side * (1 - nf), 0.0]


@pytest.mark.parametrize("roll_deg, steer_deg", [(10, 1), (30, 0.5), (30, 3), (30, 10), (45, 5), (55, 20)])
def test_agrees_with_an_independent_reference_solve(roll_deg, steer_deg):
    phi, delta = math.radians(roll_deg), math.radians(steer_deg)
    x, worst = reference_solve(S, phi, delta, independent_guess(S, phi, delta))
    assert worst < 1e-12
    r = turn_corrected(S, phi, delta)
    assert r.valid
    mg = (S.chassis.rear_mass + S.chassis.front_mass) * S.vehicle.gravity
    got = [r.front_sideslip, r.rear_sideslip, r.radius, r.yaw_rate, r.front_load / mg, r.rear_load / mg,
           r.front_lateral / mg, r.rear_lateral / mg, r.thrust / mg]
    assert np.allclose(got, x, rtol=1e-8, atol=1e-10)


def steering_torque(setup, r):
    """The rider's torque from the front assembly's balance about the steering axis, by parts.

    T = s . dH_f/dt - s . M: M the moment about the axis of the tyre forces at the contact and of
    the front frame's weight and centrifugal force at its centre. [N m]
    """
    mc = Machine(setup, float(r.roll), float(r.steer))
    c, g, om = mc.c, setup.vehicle.gravity, float(r.yaw_rate)
    lam_r = float(r.rear_sideslip)
    rear = float(r.radius) * np.array([-math.sin(lam_r), -math.cos(lam_r), 0.0])
    s = mc.axis

    def about_axis(force, point):
        return s @ np.cross(point - mc.foot, force)

    tyre = float(r.front_lateral) * mc.front_side + float(r.front_load) * Z
    pos = rear + mc.front_centre
    v_front = np.cross([0, 0, om], rear + mc.front_contact)
    spin = (v_front @ mc.front_heading) / mc.rf
    gyro = s @ np.cross([0, 0, om], c.front_wheel_inertia * spin * mc.front_axle)
    return dict(torque_tyre=-about_axis(tyre, mc.front_contact),
                torque_weight=-about_axis(np.array([0, 0, -c.front_mass * g]), mc.front_centre),
                torque_centrifugal=-about_axis(c.front_mass * om ** 2 * np.array([pos[0], pos[1], 0.0]),
                                               mc.front_centre),
                torque_gyro=gyro)


@settings(max_examples=25, deadline=None)
@given(SETUPS, hst.floats(5, 60), hst.floats(0.5, 25))
def test_rider_torque_balances_the_front_assembly(values, roll_deg, steer_deg):
    s = random_setup(values)
    r = turn_corrected(s, math.radians(roll_deg), math.radians(steer_deg))
    if not r.valid:
        return
    parts = steering_torque(s, r)
    for name, value in parts.items():
        assert getattr(r, name) == pytest.approx(value, abs=1e-9), name
    assert r.torque == pytest.approx(sum(parts.values()), abs=1e-9)
