"""Steady turning (thesis 2.1-2.3; MODEL.md 4-6; issue 4)."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import ducati_848
from motodyn_core.errors import ValidationError
from motodyn_core.turning import (REASONS, combined_cg_offset, ideal_roll, roll_angle, turn,
                                  turn_corrected, turn_published, turn_reference)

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

def _table6_residuals(r):
    """Every equilibrium of Table 6 (roll as corrected, MODEL.md 5.6), and the tyre laws."""
    om2 = r.yaw_rate ** 2
    lr, lf, D = r.rear_sideslip, r.front_sideslip, r.kinematic_steer
    xr, yr = -r.radius * np.sin(lr), -r.radius * np.cos(lr)
    xg, yg, zg = r.cg_x, r.cg_y, r.cg_z
    rg = -yg
    phi = r.roll
    ixz = M * xg * zg + 1.74 * np.cos(phi)
    r_front = np.hypot(P + xr, yr)
    gyro = np.cos(phi) * (1.05 * r.radius / 0.3149 + 0.72 * r_front / 0.2999)   # tyre-code radii
    beta = np.arcsin(np.cos(r.steer) * np.sin(phi) + np.cos(phi) * np.sin(r.steer) * math.sin(C.caster))
    return {
        "X": r.thrust - r.front_lateral * np.sin(D) + M * xg * om2 - r.drag,
        "Y": r.front_lateral * np.cos(D) + r.rear_lateral + M * yg * om2,
        "Z": M * G - r.front_load - r.rear_load,
        "roll": M * G * H * np.sin(phi) - om2 * (M * H * rg * np.cos(phi) + gyro),
        "pitch": -ixz * om2 - r.front_load * (P + xr) + M * G * xg + r.drag * zg - r.rear_load * xr,
        "yaw": (P + xr) * r.front_lateral * np.cos(D) + yr * r.front_lateral * np.sin(D)
               + r.rear_lateral * xr - r.thrust * yr + r.drag * yg,
        "tyre_f": 11200 * lf + 940 * beta - r.front_lateral,
        "tyre_r": 15800 * lr + 1320 * phi - r.rear_lateral,
        "radius": r.radius - P / (np.tan(D - lf) * np.cos(lr) + np.sin(lr)),
    }


def test_corrected_loads_and_lateral_forces_balance(cor_sweep):
    r = cor_sweep
    assert r.valid.all()
    assert np.allclose(r.front_load + r.rear_load, M * G, rtol=0, atol=1e-9)
    rg = r.radius * np.cos(r.rear_sideslip) - H * math.sin(D30)
    assert np.allclose(r.front_lateral * np.cos(r.kinematic_steer) + r.rear_lateral,
                       M * r.yaw_rate ** 2 * rg, rtol=1e-12)
    # Both lateral forces point into the turn (MODEL.md 5.2).
    assert np.all(r.front_lateral > 0) and np.all(r.rear_lateral > 0)


def test_torque_a_few_newton_metres_at_30_degrees(cor_sweep):
    t = cor_sweep.torque
    assert np.all(np.abs(t) < 5)
    assert t.max() > 0 > t.min()     # its sign changes along the sweep (MODEL.md 5.7)
    parts = (cor_sweep.torque_tyre + cor_sweep.torque_gyro + cor_sweep.torque_weight
             + cor_sweep.torque_centrifugal)
    assert np.allclose(parts, t, rtol=0, atol=1e-12)
    # Weight and centrifugal force of the front assembly nearly cancel; gyroscopics help steer in.
    assert np.all(cor_sweep.torque_gyro > 0) and np.all(cor_sweep.torque_weight < 0)


def test_corrected_trends(cor_sweep):
    assert np.all(np.diff(cor_sweep.radius) < 0)
    assert np.all(np.diff(cor_sweep.speed) < 0)
    assert np.all(np.diff(cor_sweep.front_load) > 0)


def test_continuous_along_a_sweep():
    r = turn_corrected(S, D30, rad(np.linspace(0.5, 10, 2000)))
    for name in ("torque", "front_sideslip", "rear_sideslip", "front_load", "thrust"):
        x = getattr(r, name)
        step = np.abs(np.diff(x))
        assert step.max() < 20 * np.median(step) + 1e-9, name


@settings(max_examples=60, deadline=None)
@given(hst.floats(5, 55), hst.floats(0.3, 20))
def test_every_table_6_equation_holds(roll_deg, steer_deg):
    r = turn_corrected(S, math.radians(roll_deg), math.radians(steer_deg))
    if not r.valid:
        assert r.reason in REASONS[1:]
        return
    for name, res in _table6_residuals(r).items():
        scale = {"roll": M * G * H, "pitch": M * G * P, "yaw": M * G * P, "radius": r.radius}.get(name, M * G)
        assert abs(res) < 1e-9 * scale, (name, res)


def test_agrees_with_slow_reference_solve():
    rolls, steers = [10, 30, 45, 55], [0.5, 3, 10, 20]
    grid = turn_corrected(S, rad(rolls)[:, None], rad(steers)[None, :])
    for i, ro in enumerate(rolls):
        for j, st in enumerate(steers):
            ref = turn_reference(S, math.radians(ro), math.radians(st))
            assert ref.valid == grid.valid[i, j]
            if ref.valid:
                for name in ("front_sideslip", "rear_sideslip", "radius", "torque", "front_lateral"):
                    a, b = getattr(ref, name), getattr(grid, name)[i, j]
                    assert a == pytest.approx(b, rel=1e-8, abs=1e-8), name


def test_exact_kinematics_reduce_to_small_angle_form():
    r = turn_corrected(S, rad(30), rad(0.1))
    assert r.kinematic_steer == pytest.approx(math.cos(C.caster) * math.radians(0.1) / math.cos(D30), rel=1e-3)


def test_masked_points_with_reasons():
    r = turn_corrected(S, rad([0, 30, 90, -5, np.nan])[:, None], rad([0, 5, 45])[None, :])
    assert r.valid[1, 1] and r.valid.sum() == 1
    assert r.reason[0, 1] == REASONS[1] and "straight running" in r.reason[0, 1]
    assert r.reason[1, 0] == REASONS[2] and r.reason[1, 2] == REASONS[2]
    assert np.isnan(r.torque[0, 1]) and np.isfinite(r.torque[1, 1])
    assert (r.reason[r.valid] == "").all()


def test_no_steady_turn_is_masked_not_wrong():
    # Near 90 degrees of roll the balance or the radius fails: masked with a reason, never inf.
    r = turn_corrected(S, rad(np.linspace(60, 89.9, 50)), rad(25))
    assert np.all(np.isfinite(r.torque[r.valid]))
    assert all(x in REASONS for x in r.reason.ravel())
    p = turn_published(S, rad(89.99), rad(1))
    assert np.isfinite(p.torque) or not p.valid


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
