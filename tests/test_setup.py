"""Setups as data: preset values, validation, JSON round trip, migration of version-1 files."""

import dataclasses
import json
import math

import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from pathlib import Path

from motodyn_core import CV, RPM, Setup, ValidationError, ducati_848, setup_from_json, setup_to_json
from motodyn_core.presets import DUCATI_848

V1_FILE = Path(__file__).parent / "data" / "setup_v1.json"


def test_preset_matches_table_5():
    s = ducati_848()
    v, q = s.vehicle, s.published
    assert (q.rear_rolling_radius, v.air_density, v.drag_area, q.mass) == (0.316, 1.167, 0.35, 260.0)
    assert (v.wheelbase, q.cg_height, q.cg_from_rear) == (1.414, 0.461, 0.480)
    assert v.rolling_coefficient == 0.02
    assert q.front_wheel_radius == 0.305   # Table 9, the published handlebar torque's R_f


def test_preset_matches_figure_12_and_table_1():
    s = ducati_848()
    tr = s.transmission
    assert tr.gears == ((37, 15), (30, 17), (28, 20), (26, 22), (24, 23), (23, 24))
    assert (tr.primary_ratio, tr.front_sprocket, tr.rear_sprocket) == (1.84, 15, 39)
    # Table 1 pieces meet at 5000 and 10000 rpm: 10, 50, 140, 120 CV.
    assert [p / CV for p in s.engine.powers] == pytest.approx([10, 50, 140, 120])
    assert [w / RPM for w in s.engine.speeds] == pytest.approx([0, 5000, 10000, 11000])


def test_preset_matches_table_9():
    c = ducati_848().chassis
    assert math.degrees(c.caster) == pytest.approx(27.0)
    assert (c.trail, c.front_mass, c.front_cg_offset, c.front_cg_height) == (0.116, 30.7, 0.024, 0.461)
    assert (c.front_roll_inertia, c.front_yaw_inertia, c.steering_damping) == (1.23, 0.44, 6.8)
    assert c.front_wheel_inertia == 0.72
    assert (c.front_cornering_stiffness, c.front_camber_stiffness) == (11200, 940)
    assert (c.rear_mass, c.rear_cg_from_rear, c.rear_cg_height) == (217.5, 0.480, 0.616)
    assert (c.rear_roll_inertia, c.rear_yaw_inertia, c.rear_product_inertia) == (31.2, 21.08, 1.74)
    assert c.rear_wheel_inertia == 1.05
    assert (c.rear_cornering_stiffness, c.rear_camber_stiffness) == (15800, 1320)
    # MODEL.md 5.5: trail and caster imply a fork offset of 0.0351 m with Table 9's R_f = 0.305 m.
    assert c.fork_offset(0.305) == pytest.approx(0.0351, abs=1e-4)
    # Sharp 1971's relaxation length, 0.8 ft (the thesis has none).
    assert (c.front_relaxation_length, c.rear_relaxation_length) == (0.244, 0.244)


def test_power_curve_must_reach_the_rev_limit():
    """Issue 14, 3: '0:10, 5000:50' with an 11000 rpm limit was silently continued to 98 CV at the
    limit. Rejected, naming the field, both speeds in rpm and the remedy; a curve that ends at
    or beyond the limit is accepted."""
    d = json.loads(json.dumps(DUCATI_848))
    d["engine"].update(speeds=[0.0, 5000 * RPM], powers=[10 * CV, 50 * CV])
    with pytest.raises(ValidationError, match="ends at 5000 rpm, below the rev limit 11000 rpm; give the "
                                              "power at the rev limit") as e:
        Setup.from_dict(d)
    assert e.value.field == "engine.rev_limit" and e.value.unit == "rad/s"
    assert "at most 523.599 rad/s (5000 rpm)" in e.value.allowed
    d["engine"]["rev_limit"] = 5000 * RPM
    assert Setup.from_dict(d).engine.rev_limit == pytest.approx(5000 * RPM)
    d["engine"].update(speeds=[0.0, 12000 * RPM], rev_limit=11000 * RPM)
    assert Setup.from_dict(d).engine.speeds[-1] == pytest.approx(12000 * RPM)


def test_overall_ratio_first_gear():
    assert ducati_848().transmission.overall_ratio(1) == pytest.approx(37 / 15 * 1.84 * 39 / 15)


def _with(path, value):
    d = json.loads(json.dumps(DUCATI_848))
    sec, key = path.split(".")
    d[sec][key] = value
    return d


@pytest.mark.parametrize("path, value, words", [
    ("published.mass", 0.26, r"published.mass = 0.26 kg is out of range: allowed \[50, 1000\] kg"),
    ("published.mass", 260000, "published.mass = 260000 kg"),
    ("published.mass", -1, "out of range"),
    ("published.mass", "heavy", "must be a number"),
    ("published.mass", True, "must be a number"),
    ("published.mass", None, "must be a number"),
    ("published.cg_from_rear", 1.5, "between the wheel contacts"),
    ("published.cg_from_rear", 0.0, "out of range"),
    ("published.cg_height", 0.05, "out of range"),
    ("chassis.rear_cg_from_rear", 1.5, "between the wheel contacts"),
    ("chassis.front_relaxation_length", 0.0, r"front_relaxation_length = 0 m is out of range: allowed \(0, 2\] m"),
    ("vehicle.wheelbase", 0.5, "wheelbase = 0.5 m is out of range"),
    ("vehicle.drag_area", math.inf, "not a finite number"),
    ("transmission.front_sprocket", 0, "front_sprocket = 0 teeth is out of range"),
    ("transmission.front_sprocket", 15.5, "whole number"),
    ("transmission.rear_sprocket", -39, "out of range"),
    ("transmission.primary_ratio", 0, "primary_ratio = 0"),
    ("transmission.gears", [[37, 15], [37, 15]], "is not below gear 1"),
    ("transmission.gears", [[37, 0]], r"gears\[0\]\[1\] = 0"),
    ("transmission.gears", "37/15", "must be a list"),
    ("engine.speeds", [0, 600, 500, 1100], "breakpoint 2 .* is not above breakpoint 1"),
    ("engine.powers", [1000, -5, 3000, 2000], r"powers\[1\] = -5 W is out of range"),
    ("engine.powers", [1000, 2000], "one power per engine speed"),
    ("engine.rev_limit", 0, "rev_limit = 0"),
    ("engine.rev_limit", 12000 * RPM, "power curve ends at 11000 rpm, below the rev limit 12000 rpm"),
    ("tyres.rear", "180/55", "tyres.rear: tyre code"),
    ("chassis.front_cornering_stiffness", -11200, "front_cornering_stiffness = -11200 N/rad"),
    ("chassis.rear_mass", -217.5, "rear_mass"),
])
def test_bad_values_name_field_value_unit_range(path, value, words):
    with pytest.raises(ValidationError, match=words) as info:
        Setup.from_dict(_with(path, value))
    assert info.value.field.startswith(path.split(".")[0]) or info.value.field == path


def test_cg_below_tyre_section_radius_rejected():
    d = _with("published.cg_height", 0.12)
    d["tyres"]["rear"] = "300/35-18"   # t = 0.15 m
    with pytest.raises(ValidationError, match="published.cg_height = 0.12 m is not above the rear tyre's "
                                              "cross-section radius 0.15 m"):
        Setup.from_dict(d)


def test_unknown_and_missing_keys_are_named():
    d = json.loads(json.dumps(DUCATI_848))
    d["vehicle"]["colour"] = "red"
    del d["vehicle"]["gravity"]
    with pytest.raises(ValidationError, match="unknown key.*vehicle.colour.*missing key.*vehicle.gravity"):
        Setup.from_dict(d)
    d = json.loads(json.dumps(DUCATI_848))
    d["extra"] = 1
    with pytest.raises(ValidationError, match="unknown key.*extra"):
        Setup.from_dict(d)


def test_frozen():
    s = ducati_848()
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.published.mass = 1.0


def test_replace_revalidates():
    v = ducati_848().published
    assert dataclasses.replace(v, mass=200.0).mass == 200.0
    with pytest.raises(ValidationError):
        dataclasses.replace(v, mass=10.0)


@pytest.mark.parametrize("text, words", [
    ("{", "not valid JSON"), ("[]", "must be a JSON object"), ('{"name": NaN}', "NaN"),
    ('{"name": Infinity}', "Infinity"), ("[" * 100000 + "]" * 100000, "nested too deeply|larger"),
    (b"\xff\xfe{}", "not UTF-8"), ("x" * 70000, "larger than"),
])
def test_hostile_json_rejected(text, words):
    with pytest.raises(ValidationError, match=words):
        setup_from_json(text)


_finite = dict(allow_nan=False, allow_infinity=False)


@hst.composite
def setups(draw):
    d = json.loads(json.dumps(DUCATI_848))
    wb = draw(hst.floats(0.9, 2.4, **_finite))
    d["vehicle"].update(wheelbase=wb, drag_area=draw(hst.floats(0.05, 2.0, **_finite)))
    d["published"].update(mass=draw(hst.floats(50, 1000, **_finite)),
                          cg_from_rear=draw(hst.floats(0.05, 0.95, **_finite)) * wb,
                          cg_height=draw(hst.floats(0.2, 1.5, **_finite)))
    d["chassis"]["rear_cg_from_rear"] = draw(hst.floats(0.05, 0.5, **_finite)) * wb
    d["chassis"]["caster"] = draw(hst.floats(0.0, 0.7, **_finite))
    d["chassis"]["front_relaxation_length"] = draw(hst.floats(0.01, 2.0, **_finite))
    d["transmission"]["front_sprocket"] = draw(hst.integers(8, 30))
    d["transmission"]["rear_sprocket"] = draw(hst.integers(20, 80))
    n = draw(hst.integers(1, 7))
    speeds = sorted(draw(hst.sets(hst.floats(0, 2000, **_finite), min_size=n, max_size=n)))
    speeds.append(draw(hst.floats(speeds[-1] + 110, 3000, **_finite)))    # the curve reaches the limit
    d["engine"]["speeds"] = speeds
    d["engine"]["powers"] = draw(hst.lists(hst.floats(1, 2e6, **_finite), min_size=n + 1, max_size=n + 1))
    d["engine"]["rev_limit"] = draw(hst.floats(max(speeds[0] + 1, 100), speeds[-1], **_finite))
    d["name"] = draw(hst.text(min_size=1, max_size=80))
    return Setup.from_dict(d)


@settings(max_examples=60, deadline=None)
@given(setups())
def test_json_round_trip_is_exact(s):
    text = setup_to_json(s)
    back = setup_from_json(text)
    assert back == s
    assert setup_to_json(back) == text


@settings(max_examples=200, deadline=None)
@given(hst.recursive(hst.none() | hst.booleans() | hst.floats() | hst.integers() | hst.text(),
                     lambda kids: hst.lists(kids) | hst.dictionaries(hst.text(), kids), max_leaves=30))
def test_loader_fuzz_returns_setup_or_validation_error(value):
    try:
        text = json.dumps(value)
    except ValueError:
        return
    try:
        s = setup_from_json(text)
    except ValidationError:
        return
    assert isinstance(s, Setup)


@settings(max_examples=100, deadline=None)
@given(hst.sampled_from(sorted(f"{sec}.{k}" for sec in DUCATI_848 if isinstance(DUCATI_848[sec], dict)
                               for k in DUCATI_848[sec])),
       hst.one_of(hst.none(), hst.booleans(), hst.text(max_size=5), hst.floats(),
                  hst.integers(-10**6, 10**6), hst.lists(hst.integers(), max_size=3)))
def test_fuzz_one_field_accepts_exactly_what_lies_in_its_range(path, value):
    """A changed number is accepted exactly when it is a finite number inside its field's declared range
    (and the cross-field checks hold); what is accepted is stored as given."""
    sec, name = path.split(".")
    d = _with(path, value)
    try:
        s = Setup.from_dict(d)
    except ValidationError as exc:
        assert exc.field is not None and exc.field.split(".")[0] in (sec, "chassis", "published", "tyres",
                                                                      "engine", "transmission", "vehicle")
        return
    stored = getattr(getattr(s, sec), name)
    md = next((f.metadata for f in dataclasses.fields(getattr(s, sec)) if f.name == name), {})
    if "unit" in md:
        assert not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)
        lo_ok = value > md["lo"] if md["lo_open"] else value >= md["lo"]
        hi_ok = value < md["hi"] if md["hi_open"] else value <= md["hi"]
        assert lo_ok and hi_ok
        assert stored == value
    assert setup_from_json(setup_to_json(s)) == s


def test_version_1_file_loads_by_the_stated_migration():
    """A file written before the consistent machine (no version key, "cornering" section) loads: the
    thesis's chapter values move to "published", "cornering" becomes "chassis" without wheel radii
    (the tyres give them) and with the relaxation lengths at 0.244 m (docs/MODEL.md 7.2)."""
    old = json.loads(V1_FILE.read_text())
    s = setup_from_json(V1_FILE.read_bytes())
    assert s.name == "Ducati 848 saved by motodyn 0.1"
    assert (s.published.mass, s.published.cg_height, s.published.cg_from_rear) == (260.0, 0.461, 0.48)
    assert s.published.rear_rolling_radius == 0.316
    assert s.published.front_wheel_radius == old["cornering"]["front_wheel_radius"] == 0.305
    for k, val in old["cornering"].items():
        if k.endswith("wheel_radius"):
            assert not hasattr(s.chassis, k)
        else:
            assert getattr(s.chassis, k) == val
    assert s.chassis.front_relaxation_length == s.chassis.rear_relaxation_length == 0.244
    # The migrated file is the shipped preset in every number.
    assert dataclasses.replace(s, name=ducati_848().name) == ducati_848()
    text = setup_to_json(s)
    assert json.loads(text)["version"] == 2 and "cornering" not in json.loads(text)
    assert setup_from_json(text) == s


def test_unknown_version_rejected():
    d = json.loads(json.dumps(DUCATI_848))
    d["version"] = 3
    with pytest.raises(ValidationError, match="setup version 3 is not known"):
        Setup.from_dict(d)


def test_version_1_errors_still_name_the_field():
    old = json.loads(V1_FILE.read_text())
    old["vehicle"]["mass"] = 10.0
    with pytest.raises(ValidationError, match=r"published.mass = 10 kg is out of range"):
        Setup.from_dict(old)
