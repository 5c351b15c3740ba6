"""AppTest: setups page, JSON upload/download, links; errata page (issues 5 and 6)."""

import pytest

from motodyn_core import ducati_848, setup_from_json
from motodyn_ui.state import decode_setup, encode_setup
from tests.conftest import app, download, no_exception


def test_form_apply_valid_and_invalid():
    at = app("pages/setups.py")
    no_exception(at)
    at.number_input(key="set_A.published.mass").set_value(200.0)
    at.button[0].click().run()   # the form's submit button (first on the page: setup A's form)
    no_exception(at)
    assert at.session_state["setup_A"].published.mass == 200.0
    at.number_input(key="set_A.published.mass").set_value(20.0)
    at.button[0].click().run()
    no_exception(at)
    assert any("published.mass = 20 kg is out of range" in e.value for e in at.error)
    assert at.session_state["setup_A"].published.mass == 200.0


def test_form_shows_degrees_and_rpm():
    at = app("pages/setups.py")
    assert at.number_input(key="set_A.chassis.caster").value == pytest.approx(27.0)
    assert at.number_input(key="set_A.engine.rev_limit").value == pytest.approx(11000.0)
    assert at.text_input(key="set_A.curve").value == "0:10, 5000:50, 10000:140, 11000:120"
    at.text_input(key="set_A.curve").set_value("0:10, 6000:60, 5000:140")
    at.button[0].click().run()
    assert any("is not above breakpoint" in e.value for e in at.error)
    at.text_input(key="set_A.gears").set_value("37/15, 30-17")
    at.button[0].click().run()
    assert any("'30-17' is not written as a/b" in e.value for e in at.error)


def test_download_json_round_trips():
    at = app("pages/setups.py")
    text = download(at, "json_A")
    assert setup_from_json(text) == ducati_848()


def test_copy_and_reset_buttons():
    at = app("pages/setups.py")
    at.number_input(key="set_A.published.mass").set_value(222.0)
    at.button[0].click().run()
    at.button(key="copy_B").click().run()
    assert at.session_state["setup_B"].published.mass == 222.0
    at.button(key="reset_A").click().run()
    no_exception(at)
    assert at.session_state["setup_A"] == ducati_848()
    # The form shows the reset value: widgets resync when the setup changes elsewhere.
    assert at.number_input(key="set_A.published.mass").value == 260.0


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
