"""Performance envelope (issue 13): closed forms, the corrected launch model's limits, friction circles."""

import math

import hypothesis.strategies as hst
import numpy as np
import pytest
from hypothesis import given, settings

from motodyn_core import ValidationError, ducati_848
from motodyn_core.envelope import (EnvelopeOptions, best_gear, gg_envelope, lean_limit_ideal_roll,
                                   max_brake, max_drive, max_lateral)
from motodyn_core.gearing import thrust_curves
from motodyn_core.machine import mass_properties
from motodyn_core.rectilinear import AccelerationOptions, traction_threshold, wheelie_threshold
from motodyn_core.setup import RPM
from motodyn_core.turning import roll_angle

SETUP = ducati_848()
MP = mass_properties(SETUP)
M, B, H = MP.mass, MP.cg_from_rear, MP.cg_height
P, G = SETUP.vehicle.wheelbase, SETUP.vehicle.gravity
BARE = dict(aerodynamic_drag=False, rolling_resistance=False)


def test_lean_limit_inverts_the_real_roll_of_thesis_2_3_1():
    # MODEL.md 6: phi_i = 30 deg, t = 0.06 m, h = 0.616 m gives phi = 33.09 deg.
    assert math.degrees(lean_limit_ideal_roll(math.radians(33.09), cg_height=0.616, section_radius=0.06)) \
        == pytest.approx(30.0, abs=0.01)
    phi = np.radians([10.0, 40.0, 56.0, 65.0])
    ideal = lean_limit_ideal_roll(phi, cg_height=H, section_radius=SETUP.section_radius)
    assert roll_angle(ideal, cg_height=H, section_radius=SETUP.section_radius) == pytest.approx(phi, rel=1e-12)


def test_lateral_limit_is_mu_g_without_resistance():
    # Both tyres carry their static share of m a_y: each saturates at a_y = mu g.
    opts = EnvelopeOptions(friction_coefficient=1.0, lean_limit=math.radians(70.0), **BARE)
    res = max_lateral(SETUP, [0.0, 30.0, 80.0], opts)
    assert res.value == pytest.approx(1.0 * G, rel=1e-12)
    assert list(res.limit) == ["grip"] * 3


def test_lateral_limit_from_the_lean_limit():
    opts = EnvelopeOptions(friction_coefficient=2.0, lean_limit=math.radians(50.0), **BARE)
    res = max_lateral(SETUP, 20.0, opts)
    assert res.limit == "lean"
    ideal = math.atan(res.value / G)
    assert math.degrees(roll_angle(ideal, cg_height=H, section_radius=SETUP.section_radius)) \
        == pytest.approx(50.0, rel=1e-12)


def test_lateral_limit_falls_with_speed_when_drag_uses_rear_grip():
    res = max_lateral(SETUP, np.linspace(30.0, 80.0, 11))
    assert np.all(np.diff(res.value) < 0)
    assert res.value[-1] < 0.8 * res.value[0]


def test_drive_limit_at_zero_lateral_is_the_corrected_launch_models():
    opts = EnvelopeOptions()
    resistance = lambda v: 0.5 * SETUP.vehicle.air_density * SETUP.vehicle.drag_area * v ** 2 \
        + SETUP.vehicle.rolling_coefficient * M * G
    # Low speed: front wheel lifting (wheelie threshold of rectilinear).
    s_limit = min(traction_threshold(SETUP, 1.2), wheelie_threshold(SETUP))
    a = max_drive(SETUP, 25.0, 0.0, opts)
    assert a.limit == "wheelie"
    assert a.value == pytest.approx((s_limit - resistance(25.0)) / M, rel=1e-12)
    # Higher speeds: the best gear's engine thrust, as the gearing page draws it.
    v = np.array([40.0, 55.0, 70.0])
    curves = thrust_curves(SETUP, v, AccelerationOptions())
    best = np.where(curves.in_range, curves.thrust, 0.0).max(axis=0)
    got = max_drive(SETUP, v, 0.0, opts)
    assert list(got.limit) == ["power"] * 3
    assert got.value == pytest.approx((best - resistance(v)) / M, rel=1e-9)


def test_traction_binds_on_a_low_friction_road():
    opts = EnvelopeOptions(friction_coefficient=0.5)
    a = max_drive(SETUP, 20.0, 0.0, opts)
    assert a.limit == "traction"
    r = 0.5 * SETUP.vehicle.air_density * SETUP.vehicle.drag_area * 400 + SETUP.vehicle.rolling_coefficient * M * G
    assert a.value == pytest.approx((traction_threshold(SETUP, 0.5) - r) / M, rel=1e-12)


def test_rev_limiter_holds_top_gears_speed():
    rev = SETUP.engine.rev_limit
    v_top = rev / (SETUP.transmission.overall_ratio(6) / MP.rear_wheel_radius)
    a = max_drive(SETUP, v_top, 0.0, EnvelopeOptions(**BARE))
    assert a.limit == "rev_limit" and a.value == 0.0


def test_braking_closed_forms():
    # Both brakes: mu g, or the stoppie g (p - b)/h (with rolling resistance, whose moment is in N_f).
    assert max_brake(SETUP, 30.0, 0.0, EnvelopeOptions(friction_coefficient=1.0, **BARE)).value \
        == pytest.approx(G, rel=1e-12)
    st = max_brake(SETUP, 30.0, 0.0, EnvelopeOptions(friction_coefficient=2.0, aerodynamic_drag=False))
    assert st.limit == "stoppie" and st.value == pytest.approx(G * (P - B) / H, rel=1e-12)
    # Front only: B = mu N_f with N_f = m g b/p + B h/p.
    fo = max_brake(SETUP, 30.0, 0.0, EnvelopeOptions(friction_coefficient=0.8, **BARE), front_only=True)
    assert fo.limit == "front_grip"
    assert fo.value == pytest.approx(0.8 * G * B / P / (1 - 0.8 * H / P), rel=1e-12)


def _forces(v, ay, opts):
    f = SETUP.vehicle.rolling_coefficient
    res = 0.5 * SETUP.vehicle.air_density * SETUP.vehicle.drag_area * v ** 2 + f * M * G
    cf = M * G * (B + f * H) / P
    return res, cf, M * G - cf, M * ay * B / P, M * ay * (P - B) / P


@settings(max_examples=200, deadline=None)
@given(v=hst.floats(5.0, 75.0), frac=hst.floats(0.0, 1.0), mu=hst.floats(0.6, 1.6))
def test_every_envelope_point_satisfies_both_friction_circles(v, frac, mu):
    opts = EnvelopeOptions(friction_coefficient=mu)
    ay = frac * max_lateral(SETUP, v, opts).value
    res, cf, cr, lat_f, lat_r = _forces(v, ay, opts)
    tol = 1e-6 * M * G
    s = M * max_drive(SETUP, v, ay, opts).value + res
    nf, nr = cf - s * H / P, cr + s * H / P
    assert s * s + lat_r ** 2 <= (mu * nr) ** 2 + tol * M * G
    assert lat_f <= mu * nf + tol
    b = M * max_brake(SETUP, v, ay, opts).value - res
    b2 = b + 0.001 * abs(b) + 1.0      # 0.1 % (and 1 N) more braking
    nf, nr = cf + b * H / P, cr - b * H / P
    nf2, nr2 = cf + b2 * H / P, cr - b2 * H / P
    if b < 0:
        # Near the lateral limit the rear needs drive for its load: the least drive that works.
        assert b * b + lat_r ** 2 <= (mu * nr) ** 2 + tol * M * G
        assert b2 * b2 + lat_r ** 2 > (mu * nr2) ** 2
        return
    assert lat_r <= mu * nr + tol
    cap = math.sqrt(max((mu * nf) ** 2 - lat_f ** 2, 0)) + math.sqrt(max((mu * nr) ** 2 - lat_r ** 2, 0))
    assert b <= cap + tol
    cap2 = math.sqrt(max((mu * nf2) ** 2 - lat_f ** 2, 0)) + math.sqrt(max((mu * nr2) ** 2 - lat_r ** 2, 0))
    assert b2 > cap2 or lat_r > mu * nr2


@settings(max_examples=40, deadline=None)
@given(v=hst.floats(5.0, 75.0), f1=hst.floats(0.0, 1.0), f2=hst.floats(0.0, 1.0))
def test_longitudinal_limits_shrink_with_lateral_acceleration(v, f1, f2):
    amax = max_lateral(SETUP, v).value
    lo, hi = sorted((f1 * amax, f2 * amax))
    assert max_drive(SETUP, v, hi).value <= max_drive(SETUP, v, lo).value + 1e-12
    assert max_brake(SETUP, v, hi).value <= max_brake(SETUP, v, lo).value + 1e-9
    assert max_drive(SETUP, v, -hi).value == max_drive(SETUP, v, hi).value


def test_gg_envelope_shapes_and_extremes():
    one = gg_envelope(SETUP, 40.0, n=42)   # 21 points a side: a_y = 0 on both
    assert one.long_accel.shape == one.lat_accel.shape == (42,)
    assert one.lat_accel.max() == pytest.approx(one.max_lateral, rel=1e-12)
    assert one.long_accel.max() == pytest.approx(one.max_drive, rel=1e-12)
    assert -one.long_accel.min() == pytest.approx(one.max_brake, rel=1e-12)
    many = gg_envelope(SETUP, [20.0, 40.0, 70.0], n=42)
    assert many.long_accel.shape == (3, 42)
    assert many.long_accel[1] == pytest.approx(one.long_accel, rel=1e-12)
    # Faster: less lateral grip (drag needs rear thrust), more braking (drag helps).
    assert many.max_lateral[2] < many.max_lateral[1]
    assert many.max_brake[2] > many.max_brake[0]


def test_best_gear_rules():
    v = np.array([5.0, 30.0, 50.0, 70.0])
    gear, w = best_gear(SETUP, v)
    assert gear[0] == 1 and w[0] == pytest.approx(8000 * RPM)   # the clutch slips at launch
    assert np.all(np.diff(gear) >= 0) and np.all(w <= SETUP.engine.rev_limit * (1 + 1e-12))
    gear9, w9 = best_gear(SETUP, np.linspace(25, 75, 51), EnvelopeOptions(shift_speed=9000 * RPM))
    assert np.all(w9[gear9 < 6] <= 9000 * RPM * (1 + 1e-12))


@pytest.mark.parametrize("kwargs", [dict(friction_coefficient=0.0), dict(friction_coefficient=float("nan")),
                                    dict(lean_limit=math.radians(80)), dict(lean_limit=True),
                                    dict(aerodynamic_drag=1), dict(shift_speed=-1.0), dict(launch_speed=1e5)])
def test_bad_options(kwargs):
    with pytest.raises(ValidationError) as exc:
        EnvelopeOptions(**kwargs)
    assert exc.value.field == next(iter(kwargs))


def test_bad_inputs():
    with pytest.raises(ValidationError, match="shift engine speed"):
        max_drive(SETUP, 20.0, 0.0, EnvelopeOptions(shift_speed=12000 * RPM))
    with pytest.raises(ValidationError):
        max_lateral(SETUP, -1.0)
    with pytest.raises(ValidationError):
        max_drive(SETUP, 20.0, float("inf"))
    with pytest.raises(ValidationError):
        gg_envelope(SETUP, 20.0, n=3)
    with pytest.raises(ValidationError):
        max_brake(SETUP, 20.0, options=AccelerationOptions())


def test_every_public_function_of_the_lap_modules_documents_its_arguments():
    import inspect

    import motodyn_core.braking as br
    import motodyn_core.envelope as en
    import motodyn_core.laptime as lt
    for mod in (br, en, lt):
        for name in mod.__all__:
            obj = getattr(mod, name)
            if inspect.isfunction(obj):
                doc = inspect.getdoc(obj) or ""
                assert "Parameters" in doc and "Returns" in doc, f"{mod.__name__}.{name}"
                for param in inspect.signature(obj).parameters:
                    assert f"{param} :" in doc or f", {param}" in doc or f"{param}," in doc, \
                        f"{mod.__name__}.{name} does not document {param}"
