"""Bad input everywhere (issue 6): every setup field, every model input, every form field.

Each case either is a valid value (and then the result is finite) or is refused with a
ValidationError whose message names the field; nothing else may happen.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import Setup, ValidationError, ducati_848, parse_tyre_code, setup_from_json
from motodyn_core.presets import DUCATI_848
from motodyn_core.rectilinear import AccelerationOptions, simulate_corrected, simulate_published
from motodyn_core.turning import REASONS, roll_angle, turn_corrected, turn_published
from tests.conftest import app, no_exception

FIELDS = [(sec, k) for sec, d in DUCATI_848.items() if isinstance(d, dict) for k in d]
BAD = hst.one_of(hst.none(), hst.just(0), hst.just(-1.0), hst.just(math.nan), hst.just(math.inf),
                 hst.just(1e12), hst.just("12"), hst.just([1]), hst.booleans(),
                 hst.floats(-1e7, 1e7, allow_nan=False))


@settings(max_examples=400, deadline=None)
@given(field=hst.sampled_from(FIELDS), value=BAD, scale=hst.sampled_from([None, 1e-3, 1e3]))
def test_any_setup_field_with_any_bad_value_is_refused_by_name_or_runs_finitely(field, value, scale):
    """A value (or the preset's own value scaled by 1e-3 or 1e3) is refused with a message naming its
    field, or accepted and then every model runs finitely on it."""
    section, key = field
    d = json.loads(json.dumps(DUCATI_848))
    orig = d[section][key]
    d[section][key] = orig * scale if scale and isinstance(orig, float) else value
    try:
        s = Setup.from_dict(d)
    except ValidationError as exc:
        assert section in str(exc), str(exc)
        assert key in str(exc) or section == "tyres", str(exc)
        return
    run = simulate_corrected(s, AccelerationOptions(duration=5.0))
    assert np.all(np.isfinite(run.speed)) and np.all(np.isfinite(run.front_load))
    res = turn_corrected(s, np.radians(30), np.radians([1.0, 5.0]))
    assert np.all(np.isfinite(res.torque[res.valid]))


@pytest.mark.parametrize("code", ["", " ", "abc", "180/55", "0/55-17", "180/-5-17", "180/55-0", "180/55-17.5.5",
                                  "1e3/55-17", "nan/55-17", "180/55-17-17", "180\x00/55-17", "180/55–17",
                                  "9" * 400, "180/55 ZR17 999999W"])
def test_malformed_tyre_codes(code):
    with pytest.raises(ValidationError, match="tyre|rim|size code"):
        parse_tyre_code(code)


@pytest.mark.parametrize("roll, steer, reason", [
    (0.0, 5.0, 1), (90.0, 5.0, 1), (-10.0, 5.0, 1), (math.nan, 5.0, 1), (math.inf, 5.0, 1), (1e9, 5.0, 1),
    (30.0, 0.0, 2), (30.0, -1.0, 2), (30.0, 31.0, 2), (30.0, math.nan, 2), (0.0, 0.0, 1),
])
def test_roll_and_steer_out_of_domain_are_masked_with_a_reason(roll, steer, reason):
    for model in (turn_published, turn_corrected):
        r = model(ducati_848(), math.radians(roll), math.radians(steer))
        assert not r.valid and r.reason == REASONS[reason]
        assert math.isnan(r.torque)


def test_roll_near_90_degrees_never_gives_inf():
    r = turn_corrected(ducati_848(), np.radians(np.linspace(80, 89.999, 200))[:, None],
                       np.radians(np.linspace(0.1, 30, 50))[None, :])
    assert np.all(np.isfinite(r.torque[r.valid]))
    assert np.all(np.isnan(r.torque[~r.valid]))


@pytest.mark.parametrize("bad", [[[1, 2], [3]], "thirty", {"roll": 1}])
def test_wrong_types_for_angles(bad):
    with pytest.raises(ValidationError):
        turn_corrected(ducati_848(), bad, 0.1)


@pytest.mark.parametrize("gear", [0, 7, -1, 2.5, "2", None, True])
def test_bad_gears(gear):
    with pytest.raises(ValidationError, match="gear"):
        simulate_published(ducati_848(), gear)


def test_big_setup_files_and_deep_nesting():
    with pytest.raises(ValidationError, match="larger than|bytes"):
        setup_from_json(b" " * (3 * 1024 * 1024))
    with pytest.raises(ValidationError, match="nested|object"):
        setup_from_json("[" * 30_000 + "]" * 30_000)
    nested = {"name": "x"}
    for _ in range(500):
        nested = {"vehicle": nested}
    with pytest.raises(ValidationError):
        setup_from_json(json.dumps(nested)[:60_000])


def test_upload_size_is_capped_in_streamlit_config_at_the_cores_largest_file():
    import tomllib
    from motodyn_core.setup import MAX_JSON_BYTES
    from motodyn_core.tracks import MAX_CSV_BYTES
    from tests.conftest import ROOT
    cfg = tomllib.loads((ROOT / ".streamlit" / "config.toml").read_text())
    # Streamlit's limit is in MiB: a track the core reads is never refused by the upload, nothing larger passes.
    assert cfg["server"]["maxUploadSize"] * 1024 * 1024 == MAX_CSV_BYTES >= MAX_JSON_BYTES


def test_roll_angle_rejects_cg_below_tyre():
    with pytest.raises(ValidationError, match="below the centre of gravity"):
        roll_angle(0.5, cg_height=0.05, section_radius=0.09)


# ---------------------------------------------------------------- the setups form, every field

FORM_FIELDS = [(sec, f.name) for sec in ("vehicle", "chassis", "transmission", "engine", "published")
               for f in dataclasses.fields(getattr(ducati_848(), sec)) if "unit" in f.metadata]


@pytest.fixture(scope="module")
def setups_page():
    return app("pages/setups.py")


@pytest.mark.parametrize("section, key", FORM_FIELDS)
@pytest.mark.parametrize("value", ["0", "-5", "1e9", "", "twelve"])
def test_form_field_bad_values_keep_the_setup(setups_page, section, key, value):
    """Every number of the form, typed wrong: refused under its own label with the setup kept, or
    (where the value is allowed) applied in SI."""
    at = setups_page
    at.session_state["setup_A"] = ducati_848()
    at.session_state["rev_A"] += 1
    at.run()
    box = at.text_input(key=f"set_A.{section}.{key}")
    label = box.label.split(" [")[0].removesuffix(" (stability model)")
    box.set_value(value)
    [apply] = [b for b in at.button if b.label == "Apply to setup A"]
    apply.click().run()
    no_exception(at)
    after = at.session_state["setup_A"]
    errors = [e.value for e in at.error]
    if errors:
        assert any(label in e for e in errors), (label, errors)
        assert after == ducati_848()
        assert at.text_input(key=f"set_A.{section}.{key}").value != value or value == ""
    else:
        assert value not in ("", "twelve")
        # The form shows degrees and rpm where the setup holds rad and rad/s.
        to_si = {"caster": math.radians, "steering_lock": math.radians,
                 "rev_limit": lambda rpm: rpm * 2 * math.pi / 60}.get(key, float)
        assert getattr(getattr(after, section), key) == pytest.approx(to_si(float(value)))
