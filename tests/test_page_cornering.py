"""AppTest: cornering page (issue 5)."""

import dataclasses

import numpy as np
import pytest

from motodyn_core import ducati_848
from motodyn_core.tables import to_csv, turning_columns
from motodyn_core.turning import turn_corrected, turn_published
from tests.conftest import app, chart, download, no_exception, trace, move


def steers():
    return np.radians(np.linspace(1.3, 12.5, 120))


def test_defaults_match_core():
    at = app("pages/cornering.py")
    no_exception(at)
    ref = turn_corrected(ducati_848(), np.radians(30.0), steers())
    tq = trace(chart(at, "turn_fig29_33"), "A: torque")
    assert np.allclose(tq["y"], ref.torque)
    assert np.allclose(tq["x"], np.degrees(steers()))
    parts = [t["name"] for t in chart(at, "turn_fig29_33")["data"]]
    assert any("gyro" in p for p in parts)
    assert np.allclose(trace(chart(at, "turn_fig29_33"), "A", 0)["y"], ref.radius)
    assert np.allclose(trace(chart(at, "turn_fig29_33"), "A", 1)["y"], ref.speed * 3.6)
    for key in ("turn_family_fig", "turn_roll_fig", "turn_style_fig"):
        assert chart(at, key)["data"]
    at.radio(key="turn_view").set_value("Figures 31 and 32: tyre forces and thrust").run()
    no_exception(at)
    forces = chart(at, "turn_fig31")
    assert np.allclose(trace(forces, "A", 0)["y"], ref.front_load)
    assert np.allclose(trace(chart(at, "turn_fig32"), "A")["y"], ref.thrust)


def test_published_variant_and_roll_slider():
    at = app("pages/cornering.py")
    move(at, "radio", "turn_variant", "published")
    move(at, "slider", "turn_roll", 30.0)
    tq = trace(chart(at, "turn_fig29_33"), "A: torque")
    assert 100 <= np.min(tq["y"]) and np.max(tq["y"]) <= 108
    # The published torque is an erratum: flagged where it is shown, with its size.
    note = [w.value for w in at.warning if "as published" in w.value]
    assert len(note) == 1 and "108 N m" in note[0] and "errata 2 and 7" in note[0]
    move(at, "slider", "turn_roll", 40.0)
    no_exception(at)
    ref = turn_published(ducati_848(), np.radians(40.0), steers())
    assert np.allclose(trace(chart(at, "turn_fig29_33"), "A: torque")["y"], ref.torque)


def test_csv_equals_core_and_masked_points_warn():
    at = app("pages/cornering.py")
    ref = turn_corrected(ducati_848(), np.radians(30.0), steers())
    assert download(at, "turn_csv_A") == to_csv(turning_columns(
        turn_corrected(ducati_848(), np.array([np.radians(30.0)])[:, None], np.asarray(steers())[None, :])))
    assert ref.valid.all()
    # The corrected model has a steady turn over the whole slider range of the 848 (issue 14:
    # its old masks at 70 degrees of roll were solver failures): steer past a 20 degree lock instead.
    s = at.session_state["setup_A"]
    at.session_state["setup_A"] = dataclasses.replace(
        s, chassis=dataclasses.replace(s.chassis, steering_lock=np.radians(20.0)))
    move(at, "slider", "turn_steer", (5.0, 30.0))
    no_exception(at)
    assert "no steady turn" in at.warning[0].value
    y = np.asarray(trace(chart(at, "turn_fig29_33"), "A: torque")["y"], dtype=float)
    assert np.isnan(y).any() and np.isfinite(y).any()     # gaps, not numbers


def test_caster_slider_reaches_setup():
    at = app("pages/cornering.py")
    move(at, "slider", "turn_caster.A", 24.0)
    no_exception(at)
    assert np.degrees(at.session_state["setup_A"].chassis.caster) == pytest.approx(24.0)


def test_overlay_b():
    at = app("pages/cornering.py")
    at.session_state["compare"] = True
    at.run()
    names = [t["name"] for t in chart(at, "turn_fig29_33")["data"]]
    assert "A" in names and "B" in names


def test_roll_sweep_names_and_units():
    at = app("pages/cornering.py")
    box = at.selectbox(key="turn_family_q")
    assert not any("_" in o.replace("R_cr", "").replace("N_f", "").replace("N_r", "").replace("F_sf", "")
                   .replace("F_sr", "") for o in box.options)
    assert "speed (km/h)" in box.options
    move(at, "selectbox", "turn_family_q", "speed")
    fig = chart(at, "turn_family_fig")
    assert fig["layout"]["yaxis"]["title"]["text"] == "speed (km/h)"
    ref = turn_corrected(ducati_848(), np.radians([[20.0], [30.0], [40.0], [50.0]]), steers()[None, :])
    assert np.allclose(fig["data"][0]["y"], ref.speed[0] * 3.6, equal_nan=True)


def test_glossary_and_torque_sign_convention():
    at = app("pages/cornering.py")
    text = " ".join(m.value for m in at.markdown)
    for symbol in ("| φ (roll) |", "| δ (steer) |", "| R_cr |", "| F_sf, F_sr |", "| M | handlebar torque | N m |"):
        assert symbol in text
    assert "positive turns the handlebar\nfurther into the turn" in text
    assert "N m" in text and "Nms" not in text


def test_caster_and_cg_sliders_share_the_acceleration_pages_ranges():
    from motodyn_ui.figures import RANGES

    at = app("pages/cornering.py")
    assert (at.slider(key="turn_cgh.A").min, at.slider(key="turn_cgh.A").max) == RANGES["chassis.rear_cg_height"][:2]
    assert (at.slider(key="turn_trail.A").min, at.slider(key="turn_trail.A").max) == RANGES["chassis.trail"][:2]


VIEWS = ["Figures 29 and 33: radius, speed and handlebar torque", "Figures 31 and 32: tyre forces and thrust"]


@pytest.mark.parametrize("which", ["A", "B"])
@pytest.mark.parametrize("kind, key, values", [
    ("radio", "turn_variant", ["published", "corrected"]), ("slider", "turn_roll", [40.0, 35.0]),
    ("slider", "turn_steer", [(2.0, 20.0), (1.3, 12.5)]), ("slider", "turn_caster", [25.0, 22.0]),
    ("slider", "turn_trail", [0.1, 0.13]), ("slider", "turn_cgh", [0.65, 0.55]),
    ("multiselect", "turn_family", [[20, 45], [10, 30, 50]]), ("selectbox", "turn_family_q", ["speed", "thrust"]),
    ("slider", "turn_ideal", [30.0, 45.0]), ("slider", "turn_rider", [90.0, 60.0]),
    ("slider", "turn_shift", [0.3, 0.1]), ("radio", "turn_view", [VIEWS[1], VIEWS[0]])])
def test_each_control_reruns_all_it_changes(kind, key, values, which):
    # Each control reruns only some fragments (issue 14, section 7): the page after each move must be the
    # page of a full run (tests.conftest.move), for setup A and for setup B overlaid.
    at = app("pages/cornering.py")
    at.session_state["edit_target"], at.session_state["compare"] = which, True
    at.run()
    move(at, "slider", f"turn_trail.{which}", 0.115)   # a setup's first edit renames it: the whole page reruns
    key = f"{key}.{which}" if key in ("turn_caster", "turn_trail", "turn_cgh") else key
    for value in values:
        move(at, kind, key, value)


def test_roll_angle_section_is_drawn_at_the_height_its_legend_gives():
    at = app("pages/cornering.py")
    tyre = chart(at, "turn_roll_fig")["data"][1]
    assert tyre["name"] == "120 mm tyre, h = 0.598 m"
    from motodyn_core.turning import roll_angle
    ideal = np.radians(np.linspace(0, 55, 56))
    assert np.allclose(tyre["y"],
                       np.degrees(roll_angle(ideal, cg_height=0.598, section_radius=0.06)), rtol=1e-12)
