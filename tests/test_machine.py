"""The consistent machine (docs/MODEL.md 7): one set of numbers behind every corrected model."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import ValidationError, ducati_848, mass_properties, parse_tyre_code
from motodyn_core.machine import front_frame_centre, rectilinear_body
from motodyn_core.rectilinear import simulate_corrected, simulate_published

S = ducati_848()
MP = mass_properties(S)


def test_ducati_848_totals_from_table_9():
    # Table 9: M_r = 217.5 kg at (0.480, 0.616) m, M_f = 30.7 kg; tyres 180/55 ZR17 and 120/70 ZR17 (tire.m).
    assert MP.mass == pytest.approx(248.2, abs=1e-12)
    assert MP.rear_wheel_radius == pytest.approx(0.3149, abs=1e-12)
    assert MP.front_wheel_radius == pytest.approx((17 * 25.4 + 2 * 0.70 * 120) / 2000, abs=1e-12)
    # The combined centre: between the two frames' centres, nearer the heavy rear frame.
    assert 0.480 < MP.cg_from_rear < MP.front_centre_x and MP.front_centre_z < MP.cg_height < 0.616
    assert (MP.cg_from_rear, MP.cg_height) == (pytest.approx(0.58347, abs=1e-5), pytest.approx(0.59818, abs=1e-5))


def test_front_centre_by_geometry():
    """The front assembly's centre lies e from the steering axis and h_f is the axis point's height."""
    c, p = S.chassis, S.vehicle.wheelbase
    foot = np.array([p + c.trail, 0.0, 0.0])                 # the axis meets the ground the trail ahead
    axis = np.array([-math.sin(c.caster), 0.0, math.cos(c.caster)])   # upwards, tilted back
    for steer in (0.0, 0.2, -0.4):
        g = np.array(front_frame_centre(c, p, steer))
        rel = g - foot
        along = rel @ axis
        off = rel - along * axis
        assert np.linalg.norm(off) == pytest.approx(c.front_cg_offset, abs=1e-12)
        # The axis point the offset starts from is at height h_f.
        assert (foot + along * axis)[2] == pytest.approx(c.front_cg_height, abs=1e-12)
        # Steering to the left (positive) moves a forward offset to the left.
        assert np.sign(g[1]) == np.sign(steer) * np.sign(c.front_cg_offset) or steer == 0.0


def test_static_loads_of_the_two_frames_sum_to_the_machine():
    """Moments of the two frames' weights about the rear contact give the machine's static front load."""
    c, p, g = S.chassis, S.vehicle.wheelbase, S.vehicle.gravity
    n_f_frames = (c.rear_mass * g * c.rear_cg_from_rear + c.front_mass * g * MP.front_centre_x) / p
    assert n_f_frames == pytest.approx(MP.mass * g * MP.cg_from_rear / p, rel=1e-14)


def test_point_masses_give_parallel_axis_inertias():
    """With the bodies' own inertias zero, the machine's inertias are those of two point masses."""
    zero = dataclasses.replace(S, chassis=dataclasses.replace(
        S.chassis, rear_roll_inertia=0.0, rear_yaw_inertia=0.0, rear_product_inertia=0.0,
        front_roll_inertia=0.0, front_yaw_inertia=0.0))
    mp = mass_properties(zero)
    pts = np.array([[S.chassis.rear_cg_from_rear, S.chassis.rear_cg_height],
                    [mp.front_centre_x, mp.front_centre_z]])
    m = np.array([S.chassis.rear_mass, S.chassis.front_mass])
    centre = m @ pts / m.sum()
    d = pts - centre
    assert mp.roll_inertia == pytest.approx(m @ d[:, 1] ** 2, rel=1e-12)
    assert mp.yaw_inertia == pytest.approx(m @ d[:, 0] ** 2, rel=1e-12)
    # z down: the integral of x z dm is minus the sum of m dx dh.
    assert mp.product_inertia == pytest.approx(-(m @ (d[:, 0] * d[:, 1])), rel=1e-12)


def test_front_inertia_turned_by_the_caster_keeps_its_trace():
    """Turning the front assembly's inertia by the caster keeps I_xx + I_zz (a rotation about y)."""
    c = S.chassis
    mp0 = mass_properties(dataclasses.replace(S, chassis=dataclasses.replace(c, caster=0.0)))
    mp1 = MP
    s0 = mp0.roll_inertia + mp0.yaw_inertia
    s1 = mp1.roll_inertia + mp1.yaw_inertia
    # Only the parallel-axis parts differ between the two (the front centre moves with the caster).
    def parallel(mp):
        pts = np.array([[c.rear_cg_from_rear, c.rear_cg_height], [mp.front_centre_x, mp.front_centre_z]])
        m = np.array([c.rear_mass, c.front_mass])
        d = pts - m @ pts / m.sum()
        return m @ (d ** 2).sum(axis=1)
    assert s1 - parallel(mp1) == pytest.approx(s0 - parallel(mp0), rel=1e-12)


def test_variants_read_different_machines_and_say_which():
    pub, cor = rectilinear_body(S, "published"), rectilinear_body(S, "corrected")
    assert (pub.mass, pub.cg_height, pub.cg_from_rear, pub.rolling_radius) == (260.0, 0.461, 0.48, 0.316)
    assert (cor.mass, cor.rolling_radius) == (MP.mass, MP.rear_wheel_radius)
    assert pub.source == "thesis chapter 1" and cor.source == "consistent machine"


def test_corrected_run_follows_the_chassis_and_published_does_not():
    heavy = dataclasses.replace(S, chassis=dataclasses.replace(S.chassis, rear_mass=317.5))
    a, b = simulate_corrected(S), simulate_corrected(heavy)
    assert b.speed[200] < a.speed[200]          # 100 kg more is slower after 2 s
    assert np.allclose(b.front_load + b.rear_load, (317.5 + 30.7) * 9.8)
    pa, pb = simulate_published(S, 4), simulate_published(heavy, 4)
    assert np.array_equal(pa.speed, pb.speed)   # Table 5's 260 kg: the chassis is not the published model's


def test_bigger_rear_tyre_lowers_rpm_at_the_same_speed():
    big = dataclasses.replace(S, tyres=dataclasses.replace(S.tyres, rear="190/55 ZR17"))
    r = parse_tyre_code("190/55 ZR17").radius
    assert mass_properties(big).rear_wheel_radius == pytest.approx(r)
    run = simulate_corrected(big)
    engaged = run.speed > 25.0          # the clutch slips up to 8000 rpm in first gear, 22.7 m/s
    ratio = run.engine_speed[engaged] / run.speed[engaged]
    gear_ratio = np.array(big.transmission.gear_ratios)[run.gear[engaged] - 1] * 1.84 * 39 / 15
    assert ratio == pytest.approx(gear_ratio / r, rel=1e-9)


def test_machine_centre_outside_wheelbase_rejected():
    with pytest.raises(ValidationError, match="outside the wheelbase|between the wheel contacts"):
        # Upright steering axis: the front centre sits e ahead of the axis foot, past the front contact.
        dataclasses.replace(S, chassis=dataclasses.replace(S.chassis, rear_cg_from_rear=1.41, front_mass=100.0,
                                                           caster=0.0))


_fin = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(mr=hst.floats(30, 600, **_fin), mf=hst.floats(1, 100, **_fin), br=hst.floats(0.1, 1.0, **_fin),
       hr=hst.floats(0.2, 1.2, **_fin), caster=hst.floats(0, 0.7, **_fin), e=hst.floats(-0.2, 0.2, **_fin))
def test_combined_centre_is_the_mass_weighted_mean(mr, mf, br, hr, caster, e):
    try:
        s = dataclasses.replace(S, chassis=dataclasses.replace(S.chassis, rear_mass=mr, front_mass=mf,
                                                               rear_cg_from_rear=br, rear_cg_height=hr,
                                                               caster=caster, front_cg_offset=e))
    except ValidationError:
        return
    mp = mass_properties(s)
    assert mp.mass == pytest.approx(mr + mf)
    # The first moment about the rear contact vanishes about the combined centre.
    assert mr * (br - mp.cg_from_rear) + mf * (mp.front_centre_x - mp.cg_from_rear) == pytest.approx(0, abs=1e-9)
    assert mr * (hr - mp.cg_height) + mf * (mp.front_centre_z - mp.cg_height) == pytest.approx(0, abs=1e-9)
    assert mp.roll_inertia > 0 and mp.yaw_inertia > 0


def test_readme_headline_figures_of_the_consistent_machine():
    """The README quotes these for the corrected model at its defaults on the consistent machine; they pin
    what motodyn computes (the reference they are compared with, Cycle World's 848 test, is pinned in
    test_rectilinear.py::test_against_cycle_world_848_test; top speed by hand in test_gearing.py)."""
    from motodyn_core.rectilinear import compute_metrics
    m = compute_metrics(simulate_corrected(S))
    assert m.time_0_100 == pytest.approx(2.97, abs=0.005)
    assert m.time_0_200 == pytest.approx(7.88, abs=0.005)
    assert m.time_quarter_mile == pytest.approx(10.32, abs=0.005)
    assert m.trap_speed_quarter_mile * 3.6 == pytest.approx(224.4, abs=0.05)
    assert m.top_speed * 3.6 == pytest.approx(269.4, abs=0.05) and m.top_speed_gear == 6
