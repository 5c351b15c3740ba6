"""AppTest: setups page, JSON upload/download, links; errata page (issues 5 and 6)."""

import pytest

from motodyn_core import ducati_848, setup_from_json
from motodyn_ui.state import decode_setup, encode_setup
from tests.conftest import app, download, no_exception


def apply(at, which="A"):
    """Press setup ``which``'s Apply button (the form's submit button) and rerun."""
    [btn] = [b for b in at.button if b.label == f"Apply to setup {which}"]
    btn.click().run()
    no_exception(at)
    return at


def errors(at) -> str:
    return " | ".join(e.value for e in at.error)


def test_form_apply_valid_and_invalid():
    at = app("pages/setups.py")
    no_exception(at)
    at.text_input(key="set_A.published.mass").set_value("200")
    apply(at)
    assert at.session_state["setup_A"].published.mass == 200.0
    assert any(s.value == "Setup A updated." for s in at.success)
    at.text_input(key="set_A.published.mass").set_value("20")
    apply(at)
    assert "Mass with rider (Table 5): 20 kg is out of range; allowed from 50 to 1000 kg" in errors(at)
    assert at.session_state["setup_A"].published.mass == 200.0
    # The rejected value leaves the field: it shows the setup's value again.
    assert at.text_input(key="set_A.published.mass").value == "200"


def test_empty_field_is_reported_as_empty_not_zero():
    at = app("pages/setups.py")
    at.text_input(key="set_A.chassis.rear_mass").set_value("")
    apply(at)
    assert "Mass M_r (frame, engine, rider) is empty" in errors(at)
    assert ": 0 kg" not in errors(at) and " = 0 " not in errors(at)
    assert at.session_state["setup_A"] == ducati_848()
    assert at.text_input(key="set_A.chassis.rear_mass").value == "217.5"


def test_errors_name_fields_as_labelled_never_internal_paths():
    at = app("pages/setups.py")
    # Inside its own range, but past the 1.43 m wheelbase: a check across fields, made by the core.
    at.text_input(key="set_A.chassis.rear_cg_from_rear").set_value("1.6")
    apply(at)
    text = errors(at)
    assert "Centre of gravity b_r ahead of the rear contact" in text
    assert "chassis." not in text and "vehicle." not in text and "published." not in text
    # The error is drawn right under its field: the next element after the field's text box.
    flat = [el for el in at.main if el.type in ("text_input", "alert", "error")]
    i = next(k for k, el in enumerate(flat) if getattr(el, "key", None) == "set_A.chassis.rear_cg_from_rear")
    assert "Centre of gravity b_r" in flat[i + 1].value


def test_form_shows_degrees_and_rpm_and_speaks_rpm_in_errors():
    at = app("pages/setups.py")
    assert at.text_input(key="set_A.chassis.caster").value == "27"
    assert at.text_input(key="set_A.engine.rev_limit").value == "11000"
    assert at.text_input(key="set_A.engine.curve").value == "0:10, 5000:50, 10000:140, 11000:120"
    at.text_input(key="set_A.engine.curve").set_value("0:10, 6000:60, 5000:140")
    apply(at)
    assert "Power curve: 5000 rpm does not come after 6000 rpm" in errors(at)
    assert "rad/s" not in errors(at)
    at.text_input(key="set_A.engine.curve").set_value("2000:10, 5000:50")
    at.text_input(key="set_A.engine.rev_limit").set_value("1500")
    apply(at)
    assert "Rev limit: 1500 rpm must lie above the curve's first point (2000 rpm)" in errors(at)
    at.text_input(key="set_A.transmission.gears").set_value("37/15, 30-17")
    apply(at)
    assert "'30-17' is not written as a/b" in errors(at)
    assert at.session_state["setup_A"] == ducati_848()


def test_degrees_and_rpm_are_applied_in_si():
    import math
    at = app("pages/setups.py")
    at.text_input(key="set_B.chassis.caster").set_value("24.5")
    at.text_input(key="set_B.engine.rev_limit").set_value("12000")
    at.text_input(key="set_B.engine.curve").set_value("0:10, 5000:50, 10000:140, 12000:110")
    apply(at, "B")
    b = at.session_state["setup_B"]
    assert b.chassis.caster == pytest.approx(math.radians(24.5))
    assert b.engine.rev_limit == pytest.approx(12000 * 2 * math.pi / 60)
    assert b.engine.powers[-1] == pytest.approx(110 * 735.5)
    assert at.session_state["setup_A"] == ducati_848()


def test_sections_carry_rider_names_and_units_without_markup():
    at = app("pages/setups.py")
    heads = [h.value for h in at.subheader]
    for title in ("Machine: rear frame with rider", "Front assembly", "Tyres", "Engine", "Transmission",
                  "Air and road",
                  "As published (thesis chapter values, used only by the as-published models)"):
        assert heads.count(title) == 2, title          # once in each setup's tab
    labels = [t.label for t in at.text_input]
    assert "Steering damper c [N·m·s/rad] (stability model)" in labels
    # Markdown eats '*' and '_'-wrapped words, '^' is no unit a rider reads.
    assert not any("*" in lab or "^" in lab for lab in labels)
    help_ = {t.key: t.help for t in at.text_input}
    assert "Read by the stability model (Sharp 1971" in help_["set_A.chassis.steering_damping"]
    assert "stability model" not in help_["set_A.chassis.rear_mass"]


def test_every_editable_field_is_read_by_a_model():
    """Every field the form offers is read by a model in motodyn_core; one that only the stability model
    reads says so."""
    import dataclasses
    import pathlib
    import re
    from tests.conftest import ROOT
    core = pathlib.Path(ROOT, "motodyn_core")
    models = [p for p in core.glob("*.py") if p.name not in ("setup.py", "presets.py", "cli.py", "tables.py",
                                                            "sharp.py", "_sharp_generated.py")]
    sources = "".join(p.read_text() for p in models)
    stability = (core / "sharp.py").read_text()
    at = app("pages/setups.py")
    offered = {t.key.removeprefix("set_A."): t for t in at.text_input if t.key.startswith("set_A.")}
    s = ducati_848()
    numeric = {f"{sec}.{f.name}" for sec in ("vehicle", "published", "engine", "transmission", "chassis")
               for f in dataclasses.fields(getattr(s, sec)) if "unit" in f.metadata}
    assert numeric <= set(offered)                     # every setup number is shown
    for path in numeric:
        name = path.split(".")[1]
        steady = re.search(rf"\.{name}\b", sources) is not None
        if name in ("front_roll_inertia", "front_yaw_inertia", "rear_yaw_inertia"):
            steady = False     # read by machine.py's whole-machine inertias, which only the stability model uses
        if not steady:
            assert re.search(rf"\.{name}\b", stability), path
            assert "stability model" in offered[path].help, path


def test_derived_machine_figures_are_shown_read_only():
    at = app("pages/setups.py")
    text = " ".join(m.value for m in at.markdown)
    # Ducati 848 preset: 217.5 + 30.7 kg; 180/55 ZR17 and 120/70 ZR17 radii (docs/MODEL.md 7.1).
    assert "total mass **248.2 kg**" in text
    assert "front **0.2999 m**, rear **0.3149 m**" in text
    at.text_input(key="set_A.chassis.front_mass").set_value("40.7")
    apply(at)
    assert "total mass **258.2 kg**" in " ".join(m.value for m in at.markdown)


def test_power_and_torque_curve_is_drawn_and_the_rule_above_it_said():
    import numpy as np
    from tests.conftest import chart
    at = app("pages/setups.py")
    fig = chart(at, "set_curve_A")
    power = fig["data"][0]
    assert list(np.asarray(power["x"])) == [0, 5000, 10000, 11000]
    assert list(np.asarray(power["y"])) == pytest.approx([10, 50, 140, 120])
    torque = np.asarray(fig["data"][1]["y"])
    # 140 CV at 10000 rpm: 140 * 735.5 W / (10000 * 2 pi / 60 rad/s) = 98.3 N m
    x = np.asarray(fig["data"][1]["x"])
    assert np.interp(10000, x, torque) == pytest.approx(98.33, abs=0.01)
    assert any("The curve must reach the rev limit" in c.value and "only the as-published model" in c.value
               for c in at.caption)
    # Above 11000 rpm the as-published model continues Table 1's last piece, 340 - 0.02 rpm CV, to zero at 17000.
    ext = [t for t in fig["data"] if t.get("name") == "as published above the last point"]
    assert ext and ext[0]["line"]["dash"] == "dash"
    assert np.asarray(ext[0]["x"])[[0, -1]] == pytest.approx([11000, 17000])
    assert np.asarray(ext[0]["y"])[[0, -1]] == pytest.approx([120, 0], abs=1e-9)
    # A curve ending below the rev limit is refused, in rpm, and the setup kept.
    at.text_input(key="set_A.engine.curve").set_value("0:10, 5000:50")
    apply(at)
    assert "rev limit" in errors(at) and "rpm" in errors(at)
    assert at.session_state["setup_A"] == ducati_848()


def test_a_and_b_downloads_never_share_a_file_name(monkeypatch):
    from streamlit.runtime.media_file_manager import MediaFileManager
    names = []
    add, add_deferred = MediaFileManager.add, MediaFileManager.add_deferred

    def spy(self, data, mimetype, coordinates, file_name=None, *args, **kwargs):
        names.append(file_name)
        return add(self, data, mimetype, coordinates, file_name, *args, **kwargs)

    def spy_deferred(self, data, mimetype, coordinates, file_name=None, **kwargs):
        names.append(file_name)
        return add_deferred(self, data, mimetype, coordinates, file_name, **kwargs)

    monkeypatch.setattr(MediaFileManager, "add", spy)
    monkeypatch.setattr(MediaFileManager, "add_deferred", spy_deferred)
    app("pages/setups.py")          # B is a copy of A: same name
    assert "motodyn_setup_A_ducati-848-thesis.json" in names
    assert "motodyn_setup_B_ducati-848-thesis.json" in names
    names.clear()
    from streamlit.testing.v1 import AppTest
    from tests.conftest import ROOT
    at = AppTest.from_file(str(ROOT / "pages" / "gearing.py"), default_timeout=60)
    at.session_state["compare"] = True           # the sidebar's overlay: both gear tables download
    at.run()
    no_exception(at)
    csv = {n for n in names if n and n.startswith("motodyn_gearing_corrected_")}
    assert csv == {"motodyn_gearing_corrected_A_ducati-848-thesis.csv",
                   "motodyn_gearing_corrected_B_ducati-848-thesis.csv"}


def test_download_json_round_trips():
    at = app("pages/setups.py")
    text = download(at, "json_A")
    assert setup_from_json(text) == ducati_848()


def test_copy_and_reset_buttons():
    at = app("pages/setups.py")
    at.text_input(key="set_A.published.mass").set_value("222")
    apply(at)
    at.button(key="copy_B").click().run()
    assert at.session_state["setup_B"].published.mass == 222.0
    at.button(key="reset_A").click().run()
    no_exception(at)
    assert at.session_state["setup_A"] == ducati_848()
    # The form shows the reset value: widgets resync when the setup changes elsewhere.
    assert at.text_input(key="set_A.published.mass").value == "260"


def test_link_encodes_both_setups_and_is_read_back():
    s = ducati_848()
    code = encode_setup(s)
    assert decode_setup(code) == s and len(code) < 2000
    at = app("app.py")
    assert decode_setup(at.query_params["a"][0] if isinstance(at.query_params["a"], list)
                        else at.query_params["a"]) == s


def test_bad_link_is_reported_and_preset_used():
    from streamlit.testing.v1 import AppTest
    from tests.conftest import ROOT
    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=60)
    at.query_params["a"] = "garbage!!"
    at.run()
    no_exception(at)
    assert any("link's setup A was not loaded" in e.value for e in at.error)
    assert at.session_state["setup_A"] == ducati_848()


def test_link_with_a_setup_loads_it():
    from streamlit.testing.v1 import AppTest
    from tests.conftest import ROOT
    import dataclasses
    s = ducati_848()
    s2 = dataclasses.replace(s, name="stock -1 front", transmission=dataclasses.replace(s.transmission, front_sprocket=14))
    at = AppTest.from_file(str(ROOT / "app.py"), default_timeout=60)
    at.query_params["b"] = encode_setup(s2)
    at.run()
    assert at.session_state["setup_B"] == s2


def test_errata_page_shows_both_variants():
    at = app("pages/errata.py")
    no_exception(at)
    df = at.table[0].value
    pub = float(df.loc["7. Handlebar torque", "as published"])
    cor = float(df.loc["7. Handlebar torque", "corrected"])
    assert 100 < pub < 108 and abs(cor) < 5
    assert float(df.loc["2. Sign of F_sf", "as published"]) < 0 < float(df.loc["2. Sign of F_sf", "corrected"])


def test_errata_csv_holds_both_variants():
    from motodyn_core.tables import to_csv, turning_columns
    from motodyn_core.turning import turn_corrected, turn_published
    import numpy as np
    at = app("pages/errata.py")
    text = download(at, "err_csv")
    steers = np.radians(np.linspace(0.5, 12.5, 97))[None, :]
    roll = np.array([np.radians(30.0)])[:, None]
    pub = to_csv(turning_columns(turn_published(ducati_848(), roll, steers))).splitlines()
    cor = to_csv(turning_columns(turn_corrected(ducati_848(), roll, steers))).splitlines()
    assert text.splitlines() == pub + cor[1:]


def test_setups_page_shows_power_in_cv_and_kw():
    at = app("pages/setups.py")
    assert any("140.0 CV (103.0 kW) at 10000 rpm" in c.value for c in at.caption)
