"""AppTest: the acceleration page (issue 5)."""

import dataclasses

import numpy as np
import pytest

from motodyn_core import ducati_848
from motodyn_core.rectilinear import AccelerationOptions, compute_metrics, simulate_corrected, simulate_published
from motodyn_core.tables import acceleration_columns, to_csv
from tests.conftest import app, chart, download, no_exception, trace, move

PAGE = "pages/acceleration.py"


def speed_trace(at):
    return trace(chart(at, "acc_fig20"), ": Ducati")


def test_defaults_render_figure_20_and_21():
    at = app(PAGE)
    no_exception(at)
    fig = chart(at, "acc_fig20")
    titles = [a["text"] for a in fig["layout"]["annotations"]]
    assert titles == ["speed (km/h)", "acceleration (m/s²)", "aerodynamic drag (N)", "engine force (N)",
                      "front wheel load (N)", "rear wheel load (N)"]
    ref = simulate_corrected(ducati_848())
    tr = speed_trace(at)
    # Decimated for the browser, but the extremes are the core's.
    assert np.max(tr["y"]) == pytest.approx(ref.speed.max() * 3.6)
    assert len(tr["x"]) <= 520
    # The acceleration trace is coloured by what limits it; the wheelie is shaded.
    names = [t.get("name", "") for t in fig["data"]]
    assert any("wheelie" in n for n in names) and any("power" in n for n in names)
    assert any(s.get("type") == "rect" for s in fig["layout"].get("shapes", []))
    at.radio(key="acc_view").set_value("Figure 21: the same run in two gears").run()
    no_exception(at)
    fig21 = chart(at, "acc_fig21")
    assert {t["name"] for t in fig21["data"]} == {"gear 1", "gear 2"}
    at.slider(key="acc_gear2").set_value(4).run()
    assert {t["name"] for t in chart(at, "acc_fig21")["data"]} == {"gear 1", "gear 4"}
    at.session_state["compare"] = True
    at.run()
    fig21 = chart(at, "acc_fig21")
    assert {t["name"] for t in fig21["data"]} == {"gear 1", "gear 4", "B: gear 1", "B: gear 4"}
    b4 = trace(fig21, "B: gear 4")
    assert b4["line"]["dash"] == "dash"
    ref = simulate_corrected(at.session_state["setup_B"], AccelerationOptions(shifting=False, start_gear=4))
    assert np.max(b4["y"]) == pytest.approx(ref.speed.max() * 3.6)


def test_sprocket_slider_changes_chart_and_matches_core():
    at = app(PAGE)
    before = np.max(speed_trace(at)["y"])
    at.slider(key="acc_front.A").set_value(14).run()
    no_exception(at)
    after = np.max(speed_trace(at)["y"])
    s = ducati_848()
    s14 = dataclasses.replace(s, transmission=dataclasses.replace(s.transmission, front_sprocket=14))
    assert at.session_state["setup_A"].transmission.front_sprocket == 14
    assert after == pytest.approx(simulate_corrected(s14).speed.max() * 3.6)
    assert after != pytest.approx(before)


@pytest.mark.parametrize("key, value, path", [
    ("acc_mass.A", 300.0, ("chassis", "rear_mass")), ("acc_cda.A", 0.5, ("vehicle", "drag_area")),
    ("acc_rear.A", 42, ("transmission", "rear_sprocket")), ("acc_cgh.A", 0.6, ("chassis", "rear_cg_height")),
    ("acc_primary.A", 1.9, ("transmission", "primary_ratio")), ("acc_cgb.A", 0.7, ("chassis", "rear_cg_from_rear")),
])
def test_each_setup_slider_reaches_the_setup_and_the_chart(key, value, path):
    at = app(PAGE)
    before = speed_trace(at)["y"].copy()
    at.slider(key=key).set_value(value).run()
    no_exception(at)
    assert getattr(getattr(at.session_state["setup_A"], path[0]), path[1]) == value
    after = speed_trace(at)["y"]
    assert len(after) != len(before) or not np.allclose(after, before)


def test_published_variant_reproduces_the_thesis_run():
    at = app(PAGE)
    at.radio(key="acc_variant").set_value("published").run()
    at.slider(key="acc_gear").set_value(4).run()
    no_exception(at)
    tr = speed_trace(at)
    assert "published" in tr["name"]
    assert np.max(tr["y"]) == pytest.approx(simulate_published(ducati_848(), 4).speed.max() * 3.6)


def test_csv_download_equals_core_numbers():
    at = app(PAGE)
    text = download(at, "acc_csv_A")
    assert text == to_csv(acceleration_columns(simulate_corrected(ducati_848())))
    assert text.splitlines()[0].startswith("time_s,speed_kmh,acceleration_ms2,drag_N,engine_force_N")


def test_overlay_b_and_metrics_difference():
    at = app(PAGE)
    at.session_state["compare"] = True
    at.slider(key="acc_front.A").set_value(14).run()
    no_exception(at)
    names = [t.get("name", "") for t in chart(at, "acc_fig20")["data"]]
    assert any(n.startswith("B:") for n in names)
    table = at.table[0].value
    assert list(table.columns) == ["A", "B", "B - A"]
    m14 = compute_metrics(simulate_corrected(at.session_state["setup_A"]))
    assert float(table.loc["0-100 km/h (s)", "A"]) == pytest.approx(m14.time_0_100, abs=0.005)
    assert table.loc["top speed limited by", "B - A"] == ""      # no difference of texts
    assert table.loc["top speed gear", "B - A"] == "0"
    assert not table.isin(["nan", "None", "-0.00"]).any().any()
    assert download(at, "acc_csv_B") != download(at, "acc_csv_A")


def _front_load_and_names(at):
    fig = chart(at, "acc_fig20")
    front = [t for t in fig["data"] if t.get("xaxis") == "x5" and "Ducati" in t.get("name", "")][0]
    return np.min(front["y"]), [t.get("name", "") for t in fig["data"]]


@pytest.mark.parametrize("hide_again", [False, True])
def test_options_switch_the_model(hide_again):
    at = app(PAGE)
    assert not at.checkbox     # the options are drawn only on demand
    at.toggle(key="acc_options").set_value(True).run()
    move(at, "checkbox", "acc_wheelie", False)
    at.checkbox(key="acc_traction").uncheck().run()
    if hide_again:
        at.toggle(key="acc_options").set_value(False).run()
        assert not at.checkbox
        at.slider(key="acc_mass.A").set_value(261.0).run()   # a rerun with the options hidden keeps them
    no_exception(at)
    lowest, names = _front_load_and_names(at)
    assert lowest < 0      # wheelie reported, not prevented
    assert not any("traction" in n for n in names)
    if hide_again:
        at.toggle(key="acc_options").set_value(True).run()
        assert at.checkbox(key="acc_wheelie").value is False and at.checkbox(key="acc_clutch").value is True


def test_invalid_combination_shows_error_and_keeps_last_result():
    at = app(PAGE)
    good = np.max(speed_trace(at)["y"])
    s = at.session_state["setup_A"]
    low = dataclasses.replace(s, engine=dataclasses.replace(s.engine, rev_limit=7000 * 2 * np.pi / 60))
    at.session_state["setup_A"] = low
    at.run()
    no_exception(at)
    assert any("not below the rev limit" in e.value and "last valid result" in e.value for e in at.error)
    assert np.max(speed_trace(at)["y"]) == pytest.approx(good)


def test_bad_setup_on_first_run_still_draws_the_widgets_that_fix_it():
    at = app(PAGE)
    s = at.session_state["setup_A"]
    at.session_state["setup_A"] = dataclasses.replace(
        s, engine=dataclasses.replace(s.engine, rev_limit=7000 * 2 * np.pi / 60))
    at.session_state["_last_good"] = {}     # as in a new session opened on a link to this setup
    at.run()
    no_exception(at)
    assert any("not below the rev limit" in e.value for e in at.error)
    assert not at.get("bidi_component")            # nothing computed, so no chart
    assert at.slider(key="acc_front.A").value == 15   # but every control is there
    assert at.radio(key="acc_variant").value == "corrected"


def test_published_run_past_the_rev_limit_is_flagged_at_the_chart():
    at = app(PAGE)
    assert not at.warning
    at.radio(key="acc_variant").set_value("published").run()
    at.slider(key="acc_gear").set_value(1).run()
    no_exception(at)
    flags = [w.value for w in at.warning]
    assert len(flags) == 1 and "15,670 rpm" in flags[0] and "11,000 rpm rev limit" in flags[0]


def test_editing_b_with_the_overlay_off_says_so_at_the_controls():
    at = app(PAGE)
    at.session_state["edit_target"] = "B"
    at.run()
    assert any("sliders edit setup B" in w.value and "Overlay setup B on A" in w.value for w in at.warning)
    at.session_state["compare"] = True
    at.run()
    assert not any("sliders edit setup B" in w.value for w in at.warning)


def test_b_minus_a_view():
    at = app(PAGE)
    at.radio(key="acc_view").set_value("B - A: time difference").run()
    no_exception(at)
    assert "Overlay setup B on A" in at.info[0].value and not at.get("bidi_component")
    at.session_state["compare"] = True
    at.session_state["edit_target"] = "B"
    at.run()
    at.slider(key="acc_mass.B").set_value(260.0).run()
    no_exception(at)
    fig = chart(at, "acc_diff")
    a = compute_metrics(simulate_corrected(at.session_state["setup_A"]))
    b = compute_metrics(simulate_corrected(at.session_state["setup_B"]))
    dist = fig["data"][0]
    assert np.interp(402.336, np.asarray(dist["x"], dtype=float), np.asarray(dist["y"], dtype=float)) == pytest.approx(b.time_quarter_mile - a.time_quarter_mile,
                                                                     abs=0.01)
    # B was edited by its slider, and says so in its name (and so in the export's file name).
    assert fig["layout"]["meta"]["filename"] == ("motodyn_acceleration-b-minus-a_corrected_ducati-848-thesis"
                                                 "_vs_ducati-848-thesis-edited")


@pytest.mark.parametrize("variant", ["corrected", "published"])
def test_setup_sliders_take_the_shared_ranges(variant):
    from motodyn_ui.figures import RANGES

    at = app(PAGE)
    at.radio(key="acc_variant").set_value(variant).run()
    sfx = "_pub" if variant == "published" else ""
    sec = "published" if variant == "published" else "chassis"
    keys = {"acc_front": "transmission.front_sprocket", "acc_rear": "transmission.rear_sprocket",
            "acc_primary": "transmission.primary_ratio", "acc_cda": "vehicle.drag_area",
            "acc_mass" + sfx: f"{sec}.{'mass' if sfx else 'rear_mass'}",
            "acc_cgh" + sfx: f"{sec}.{'cg_height' if sfx else 'rear_cg_height'}",
            "acc_cgb" + sfx: f"{sec}.{'cg_from_rear' if sfx else 'rear_cg_from_rear'}"}
    for key, path in keys.items():
        sl = at.slider(key=f"{key}.A")
        assert (sl.min, sl.max) == RANGES[path][:2], key


@pytest.mark.parametrize("which", ["A", "B"])
@pytest.mark.parametrize("variant", ["corrected", "published"])
def test_each_control_reruns_all_it_changes(which, variant):
    # Each slider reruns only some fragments (issue 14, section 7): the page after each move must be the page
    # of a full run (tests.conftest.move), for both models, for setup A and for setup B overlaid.
    at = app(PAGE)
    at.session_state["edit_target"], at.session_state["compare"] = which, True
    at.run()
    at.radio(key="acc_variant").set_value(variant).run()
    move(at, "slider", f"acc_rear.{which}", 41)   # a setup's first edit renames it: the whole page reruns
    sfx = "_pub" if variant == "published" else ""
    moves = [("slider", "acc_gear", 2), ("slider", f"acc_front.{which}", 14), ("slider", f"acc_primary.{which}", 1.9),
             ("slider", f"acc_mass{sfx}.{which}", 250.0), ("slider", f"acc_cda.{which}", 0.4),
             ("slider", f"acc_cgh{sfx}.{which}", 0.55), ("slider", f"acc_cgb{sfx}.{which}", 0.6),
             ("radio", "acc_view", "B - A: time difference")]
    for kind, key, value in moves:
        move(at, kind, key, value)
    at.toggle(key="acc_options").set_value(True).run()
    for kind, key, value in [("slider", "acc_launch", 7000), ("slider", "acc_shift_time", 0.2),
                             ("slider", "acc_mu", 1.0), ("checkbox", "acc_rev", False),
                             ("checkbox", "acc_losses", False), ("checkbox", "acc_wheelie", False),
                             ("checkbox", "acc_consistent", False)]:
        move(at, kind, key, value)
