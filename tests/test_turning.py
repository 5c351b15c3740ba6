"""Steady turning (thesis 2.1-2.3; MODEL.md 4-6; issue 4)."""

import dataclasses
import math

import numpy as np
import pytest

from motodyn_core import ducati_848
from motodyn_core.errors import ValidationError
from motodyn_core.turning import (REASONS, combined_cg_offset, ideal_roll, roll_angle, turn,
                                  turn_corrected, turn_published)

S = ducati_848()
C = S.chassis
M, G, P, H, B = 217.5, 9.8, 1.414, 0.616, 0.480
D30 = math.radians(30)


def rad(x):
    return np.radians(np.asarray(x, dtype=float))


@pytest.fixture(scope="module")
def pub_sweep():
    return turn_published(S, D30, rad(np.linspace(1.3, 12.5, 57)))


@pytest.fixture(scope="module")
def cor_sweep():
    return turn_corrected(S, D30, rad(np.linspace(0.5, 10, 96)))


# ---------------------------------------------------------------- published

def test_figure_33_torque_100_to_108(pub_sweep):
    assert pub_sweep.torque.min() >= 100.0
    assert pub_sweep.torque.max() <= 108.0
    assert pub_sweep.torque[0] == pytest.approx(100, abs=0.5)
    assert pub_sweep.torque[-1] == pytest.approx(108, abs=0.5)


def test_figure_29_radius_and_speed_fall_with_steer(pub_sweep):
    assert np.all(np.diff(pub_sweep.radius) < 0)
    assert np.all(np.diff(pub_sweep.speed) < 0)


def test_figure_31_loads_and_front_force(pub_sweep):
    assert np.all(np.diff(pub_sweep.front_load) > 0)
    assert np.all(np.diff(pub_sweep.rear_load) < 0)
    assert np.all(np.diff(np.abs(pub_sweep.front_lateral)) > 0)
    # Rear tyre loads are two to three times the front's (2.3.4).
    assert np.all((pub_sweep.rear_load / pub_sweep.front_load > 1.8) &
                  (pub_sweep.rear_load / pub_sweep.front_load < 3))


def test_figure_32_thrust_magnitude_grows_with_steer(pub_sweep):
    assert np.all(np.diff(np.abs(pub_sweep.thrust[5:])) > 0)


def test_published_satisfies_the_listings_own_equations(pub_sweep):
    r = pub_sweep
    A = r.effective_steer
    om2 = r.yaw_rate ** 2
    xr, yr = -r.radius * np.sin(r.rear_sideslip), -r.radius * np.cos(r.rear_sideslip)
    # X and Y equations of Table 6 with the listing's angle A.
    assert np.allclose(r.thrust - r.front_lateral * np.sin(A) + M * r.cg_x * om2 - r.drag, 0, atol=1e-8)
    assert np.allclose(r.front_lateral * np.cos(A) + r.rear_lateral + M * r.cg_y * om2, 0, atol=1e-8)
    assert np.allclose(r.front_load + r.rear_load, M * G)
    # Pitch with the listing's I_xz = M X_G Z_G + I_xr cos(phi).
    ixz = M * r.cg_x * r.cg_z + 31.2 * math.cos(D30)
    assert np.allclose(-ixz * om2 - r.front_load * (P + xr) + M * G * r.cg_x + r.drag * r.cg_z
                       - r.rear_load * xr, 0, atol=1e-8)
    # The listing's speed and sideslips.
    assert np.allclose(r.speed, np.sqrt(math.tan(D30) * 9.8 * r.radius))
    assert r.front_sideslip[0] == pytest.approx((1 - 940) * D30 / 11200)
    # MODEL.md 5.2: the printed F_sf violates the yaw equation (by about 1200 N m).
    yaw = (P + xr) * r.front_lateral * np.cos(A) + yr * r.front_lateral * np.sin(A) \
        + r.rear_lateral * xr - r.thrust * yr + r.drag * r.cg_y
    assert np.all(np.abs(yaw) > 500)


def test_published_vectorized_grid_and_scalar():
    g = turn_published(S, rad([[20], [30], [40]]), rad([2, 4, 6, 8]))
    assert g.torque.shape == (3, 4) and g.valid.all()
    one = turn_published(S, D30, math.radians(4))
    assert isinstance(one.torque, float)
    assert one.torque == pytest.approx(g.torque[1, 1])


# ---------------------------------------------------------------- corrected

def test_lateral_forces_point_into_the_turn(cor_sweep):
    r = cor_sweep
    assert r.valid.all()
    # MODEL.md 5.2: the printed F_sf points out of the turn; both point in once corrected.
    assert np.all(r.front_lateral > 0) and np.all(r.rear_lateral > 0)
    # The tyres carry the whole machine's centrifugal force: about m g tan(phi) less the wheels'
    # gyroscopic share of the roll balance (a few per cent at these speeds), never more.
    m = C.rear_mass + C.front_mass
    side = (r.front_lateral * np.cos(r.kinematic_steer) + r.rear_lateral) \
        / (m * S.vehicle.gravity * math.tan(D30))
    assert np.all((side > 0.85) & (side < 1.0))


def test_torque_a_few_newton_metres_at_30_degrees(cor_sweep):
    t = cor_sweep.torque
    assert np.all(np.abs(t) < 5)
    assert t.max() > 0 > t.min()     # its sign changes along the sweep (MODEL.md 5.7)
    # Weight and centrifugal force of the front assembly nearly cancel; gyroscopics help steer in.
    assert np.all(cor_sweep.torque_gyro > 0) and np.all(cor_sweep.torque_weight < 0)
    assert np.all(np.abs(cor_sweep.torque_weight + cor_sweep.torque_centrifugal)
                  < 0.2 * np.abs(cor_sweep.torque_weight))


def test_torque_parts_vanish_in_their_limits():
    steers = rad([1, 5, 10, 20])
    base = turn_corrected(S, D30, steers)
    assert np.all(np.abs(base.torque_weight) > 1) and np.all(np.abs(base.torque_centrifugal) > 1)
    assert np.all(np.abs(base.torque_gyro) > 1)
    # No front offset e: the front assembly's centre is on the steering axis, no lever arm.
    no_e = turn_corrected(dataclasses.replace(S, chassis=dataclasses.replace(C, front_cg_offset=0.0)),
                          D30, steers)
    assert no_e.valid.all()
    assert np.all(np.abs(no_e.torque_weight) < 1e-12) and np.all(np.abs(no_e.torque_centrifugal) < 1e-12)
    assert np.all(np.abs(no_e.torque_gyro) > 1)
    # No front wheel inertia: no gyroscopic torque, the other parts remain.
    no_i = turn_corrected(dataclasses.replace(S, chassis=dataclasses.replace(C, front_wheel_inertia=0.0)),
                          D30, steers)
    assert no_i.valid.all()
    assert np.all(no_i.torque_gyro == 0) and np.all(np.abs(no_i.torque_weight) > 1)
    # Without any wheel spin the roll balance is the point masses' alone: a faster turn.
    bare = dataclasses.replace(C, front_wheel_inertia=0.0, rear_wheel_inertia=0.0)
    assert np.all(turn_corrected(dataclasses.replace(S, chassis=bare), D30, steers).speed > base.speed)


@pytest.mark.parametrize("steer_deg", [1.0, 0.3, 0.1])
def test_lean_and_speed_go_to_zero_together(steer_deg):
    # Near zero roll V^2 is affine in phi; it vanishes at the static balance roll phi_0, where the
    # combined centre of gravity is over the line joining the (steered) contacts, a small roll out
    # of the turn that goes to 0 with the steer. There every force but the camber thrusts is 0:
    # lambda_r = -K_phir phi_0 / K_lr, lambda_f = -K_phif beta_0 / K_lf, and the radius is the
    # kinematic one of the steered contact, close to p / tan(Delta) (3.5 % less: camber slip).
    # The static geometry is rebuilt independently (tests/test_turning_balance.py).
    from scipy.optimize import brentq
    from tests.test_turning_balance import Machine

    delta = math.radians(steer_deg)

    def over_contact_line(phi):
        mc = Machine(S, phi, delta)
        return mc.front_contact[0] * mc.centre[1] - mc.front_contact[1] * mc.centre[0]

    phi0 = brentq(over_contact_line, -0.2, 0.2, xtol=1e-16)
    assert -0.0014 * steer_deg < phi0 < -0.0013 * steer_deg
    phis = np.array([1e-4, 2e-4, 3e-4, 4e-4])
    r = turn_corrected(S, phis, delta)
    assert r.valid.all()
    v2 = r.speed ** 2
    c1, c0 = np.polyfit(phis, v2, 1)
    assert np.allclose(np.polyval([c1, c0], phis), v2, rtol=1e-4)
    assert -c0 / c1 == pytest.approx(phi0, rel=1e-3)
    mc = Machine(S, phi0, delta)
    lam_f = -C.front_camber_stiffness * mc.camber / C.front_cornering_stiffness
    lam_r = -C.rear_camber_stiffness * phi0 / C.rear_cornering_stiffness
    t = math.tan(mc.kinematic_steer - lam_f)
    r0 = (mc.front_contact[0] + mc.front_contact[1] * t) / (t * math.cos(lam_r) + math.sin(lam_r))
    assert np.polyfit(v2, r.radius, 1)[1] == pytest.approx(r0, rel=1e-3)
    assert np.polyfit(v2, r.rear_sideslip, 1)[1] == pytest.approx(lam_r, rel=1e-2)
    assert np.polyfit(v2, r.front_sideslip, 1)[1] == pytest.approx(lam_f, rel=1e-2)
    kinematic = P / math.tan(mc.kinematic_steer)
    assert 0.02 < 1 - r0 / kinematic < 0.05


def test_results_scale_with_gravity():
    # Every force is m g or m Omega^2 times a length, so with the tyre stiffnesses scaled with g the
    # sideslips and radius stay, the speed goes as sqrt(g), forces and torque as g.
    k = 10.4 / 9.81
    c = C
    stiff = dict(front_cornering_stiffness=c.front_cornering_stiffness * k,
                 front_camber_stiffness=c.front_camber_stiffness * k,
                 rear_cornering_stiffness=c.rear_cornering_stiffness * k,
                 rear_camber_stiffness=c.rear_camber_stiffness * k)
    s1 = dataclasses.replace(S, vehicle=dataclasses.replace(S.vehicle, gravity=9.81))
    s2 = dataclasses.replace(s1, vehicle=dataclasses.replace(S.vehicle, gravity=9.81 * k),
                             chassis=dataclasses.replace(c, **stiff))
    rolls, steers = rad([[15], [30], [50]]), rad([1, 5, 15])
    a, b = turn_corrected(s1, rolls, steers), turn_corrected(s2, rolls, steers)
    assert a.valid.all() and b.valid.all()
    for name in ("front_sideslip", "rear_sideslip", "radius"):
        assert np.allclose(getattr(b, name), getattr(a, name), rtol=1e-9, atol=1e-12), name
    assert np.allclose(b.speed, a.speed * math.sqrt(k), rtol=1e-9)
    for name in ("front_load", "rear_load", "front_lateral", "thrust", "torque", "torque_gyro"):
        assert np.allclose(getattr(b, name), getattr(a, name) * k, rtol=1e-8, atol=1e-9), name
    # With the stiffnesses left alone, more gravity is not just a faster copy of the same turn.
    c3 = turn_corrected(dataclasses.replace(s2, chassis=c), rolls, steers)
    assert not np.allclose(c3.radius, a.radius, rtol=1e-3)


def test_corrected_trends(cor_sweep):
    assert np.all(np.diff(cor_sweep.radius) < 0)
    assert np.all(np.diff(cor_sweep.speed) < 0)
    assert np.all(np.diff(cor_sweep.front_load) > 0)


def test_continuous_along_a_sweep():
    r = turn_corrected(S, D30, rad(np.linspace(0.5, 10, 2000)))
    # No jumps: on a fine sweep the second differences are a small part of the first.
    for name in ("torque", "front_sideslip", "rear_sideslip", "front_load", "thrust", "speed"):
        x = getattr(r, name)
        assert np.abs(np.diff(x, 2)).max() < 0.02 * np.abs(np.diff(x)).max(), name


def test_exact_kinematics_reduce_to_small_angle_form():
    r = turn_corrected(S, rad(30), rad(0.1))
    assert r.kinematic_steer == pytest.approx(math.cos(C.caster) * math.radians(0.1) / math.cos(D30), rel=1e-3)


def test_masked_points_with_reasons():
    r = turn_corrected(S, rad([0, 30, 90, -5, np.nan])[:, None], rad([0, 5, 45])[None, :])
    assert r.valid[1, 1] and r.valid.sum() == 1
    assert r.reason[0, 1] == REASONS[1] and "straight running" in r.reason[0, 1]
    assert r.reason[1, 0] == REASONS[2] and r.reason[1, 2] == REASONS[2]
    assert r.reason[2, 1] == REASONS[1] and r.reason[3, 1] == REASONS[1] and r.reason[4, 2] == REASONS[1]
    assert np.isnan(r.torque[0, 1]) and np.isfinite(r.torque[1, 1])


def test_a_lifted_wheel_is_masked_where_its_load_reaches_zero():
    # A light rear frame with a high drag area at 0.5 degrees of steer: above 16 degrees of roll
    # the drag at over 250 km/h lifts the front wheel, below 40 the load returns. The loads fall
    # continuously to 0 on both sides of the masked band (1 degree steps).
    chassis = dataclasses.replace(
        C, caster=math.radians(21.5), trail=0.059, front_cg_offset=0.072, front_cg_height=0.446,
        front_mass=20.3, rear_mass=150.0, rear_cg_from_rear=0.418, rear_cg_height=0.514,
        front_wheel_inertia=0.8, rear_wheel_inertia=1.4, rear_product_inertia=4.8,
        front_cornering_stiffness=18357.0, front_camber_stiffness=712.0,
        rear_cornering_stiffness=18396.0, rear_camber_stiffness=2804.0)
    s = dataclasses.replace(S, chassis=chassis, vehicle=dataclasses.replace(
        S.vehicle, wheelbase=1.297, gravity=9.152, drag_area=0.542))
    rolls = np.arange(5.0, 66.0)
    r = turn_corrected(s, rad(rolls), math.radians(0.5))
    lifted = rolls[~r.valid]
    assert lifted[0] == 17 and lifted[-1] == 39 and lifted.size == 23
    assert all(x == REASONS[6] and "lifts" in x for x in r.reason[~r.valid])
    mg = (chassis.rear_mass + chassis.front_mass) * 9.152
    assert 0 < r.front_load[11] < 0.01 * mg and 0 < r.front_load[35] < 0.01 * mg
    assert np.all(np.diff(r.front_load[:12]) < 0) and np.all(np.diff(r.front_load[35:]) > 0)
    assert np.all(r.speed[r.valid] > 30)


def test_no_steady_turn_beyond_the_roll_where_the_centre_of_gravity_reaches_the_turn_centre():
    # At 25 degrees of steer the yaw rate grows without bound as the combined centre of gravity
    # approaches the turn centre (near 82 degrees of roll); beyond, no steady turn is found.
    rolls = np.linspace(70, 89.9, 400)
    r = turn_corrected(S, rad(rolls), rad(25))
    first = int(np.argmax(~r.valid))
    assert r.valid[:first].all() and not r.valid[first:].any()
    assert 80 < rolls[first] < 84
    assert r.yaw_rate[first - 1] > 50 > r.yaw_rate[0]
    assert math.hypot(r.cg_x[first - 1], r.cg_y[first - 1]) < 0.01
    assert np.all(np.isnan(r.torque[first:]))


def test_variant_checked():
    assert turn(S, D30, 0.1, "published").variant == "published"
    assert turn(S, D30, 0.1, "corrected").variant == "corrected"
    with pytest.raises(ValidationError, match="variant"):
        turn(S, D30, 0.1, "mixed")


def test_bad_parameters_rejected():
    with pytest.raises(ValidationError, match="front_cornering_stiffness"):
        dataclasses.replace(C, front_cornering_stiffness=-1.0)
    with pytest.raises(ValidationError, match="rear_mass"):
        dataclasses.replace(C, rear_mass=-10.0)


# ---------------------------------------------------------------- roll angle (2.3.1-2.3.2)

def test_real_roll_example_33_09():
    phi = roll_angle(math.radians(30), cg_height=0.616, section_radius=0.06)
    assert math.degrees(phi) == pytest.approx(33.09, abs=0.005)


def test_ideal_roll():
    assert ideal_roll(10.0, 10.0 / 9.8, gravity=9.8) == pytest.approx(math.radians(45) * 0 + math.atan(10))
    assert ideal_roll(np.array([0, 20]), 50).shape == (2,)


def test_wider_tyre_more_roll_higher_cg_less_roll():
    pi = math.radians(35)
    t = np.array([0.06, 0.075, 0.09])
    assert np.all(np.diff(roll_angle(pi, cg_height=0.616, section_radius=t)) > 0)
    # Figure 27: a supermotard's higher centre of gravity needs less roll.
    supersport = roll_angle(pi, cg_height=0.55, section_radius=0.09)
    supermotard = roll_angle(pi, cg_height=0.75, section_radius=0.09)
    assert supermotard < supersport


def test_rider_lean_figure_28():
    pi = math.radians(40)
    kw = dict(cg_height=0.616, section_radius=0.09)
    upright = roll_angle(pi, **kw)
    out = roll_angle(pi, cg_offset=combined_cg_offset(260, 80, -0.1), **kw)
    knee = roll_angle(pi, cg_offset=combined_cg_offset(260, 80, 0.1), **kw)
    hang = roll_angle(pi, cg_offset=combined_cg_offset(260, 80, 0.25), **kw)
    assert out > upright > knee > hang
    # The combined centre still lies on the resultant through the contact point.
    y = combined_cg_offset(260, 80, 0.25)
    lat = (0.616 - 0.09) * math.sin(hang) + y * math.cos(hang)
    up = 0.09 + (0.616 - 0.09) * math.cos(hang) - y * math.sin(hang)
    assert lat / up == pytest.approx(math.tan(pi))


@pytest.mark.parametrize("kw, words", [
    (dict(ideal=0.5, cg_height=0.06, section_radius=0.06), "below the centre of gravity"),
    (dict(ideal=0.5, cg_height=0.6, section_radius=-0.01), "section"),
    (dict(ideal=2.0, cg_height=0.6), "ideal roll"),
    (dict(ideal=math.nan, cg_height=0.6), "ideal roll"),
])
def test_roll_angle_bad_inputs(kw, words):
    ideal = kw.pop("ideal")
    with pytest.raises(ValidationError, match=words):
        roll_angle(ideal, **kw)


def test_published_turning_reads_the_setups_gravity():
    """Like the published acceleration model, the published turn uses the setup's g (the listing's 9.8 for the
    preset): V = sqrt(g tan(phi) R_cr) scales as sqrt(g) at fixed geometry."""
    moon = dataclasses.replace(S, vehicle=dataclasses.replace(S.vehicle, gravity=9.0))
    a = turn_published(S, rad(30), rad(5))
    b = turn_published(moon, rad(30), rad(5))
    assert b.radius == pytest.approx(a.radius, rel=1e-12)
    assert b.speed == pytest.approx(a.speed * math.sqrt(9.0 / 9.8), rel=1e-12)
