"""AppTest: home and tyre pages (issues 2 and 5)."""

import pytest

from motodyn_core import mass_properties, parse_tyre_code
from tests.conftest import app, chart, download, no_exception


def test_home_names_the_preset_and_links_every_page():
    at = app("app.py")
    no_exception(at)
    text = " ".join(m.value for m in at.markdown)
    assert "Ducati 848" in " ".join(h.value for h in at.subheader)
    assert "Ducati 848" in text
    links = [el.proto.page for el in at.get("page_link")]
    for p in ("tyre", "acceleration", "gearing", "cornering", "setups", "errata"):
        assert any(p in link for link in links), p
    assert at.radio(key="edit_target").value == "A"


def test_tyre_defaults_to_the_rear_tyre():
    at = app("pages/tyre.py")
    no_exception(at)
    df = at.table[0].value
    assert df.loc["radius (mm)", "value"] == pytest.approx(314.9)
    assert df.loc["cross-section radius t (mm)", "value"] == pytest.approx(90.0)
    fig = chart(at, "tyre_fig")
    assert "180/55 ZR17" in fig["layout"]["title"]["text"]


def test_new_code_updates_table_figure_and_csv():
    at = app("pages/tyre.py")
    at.text_input(key="tyre_code").set_value("130/90-16").run()
    no_exception(at)
    assert at.table[0].value.loc["radius (mm)", "value"] == pytest.approx(320.2)
    csv = download(at, "tyre_csv").splitlines()
    assert csv[0].split(",")[:7] == ["code", "width_mm", "height_mm", "rim_mm", "diameter_mm", "radius_mm",
                                     "section_radius_mm"]
    assert csv[1].startswith("130/90-16,130,117,406.4,640.4,320.2,65")


def test_bad_code_shows_error_and_keeps_last_tyre():
    at = app("pages/tyre.py")
    at.text_input(key="tyre_code").set_value("180/55").run()
    no_exception(at)
    assert "not a size code" in at.error[0].value
    assert at.table[0].value.loc["radius (mm)", "value"] == pytest.approx(314.9)


def test_apply_to_setup_b():
    at = app("pages/tyre.py")
    at.text_input(key="tyre_code").set_value("190/50 ZR17").run()
    at.button(key="tyre_apply_B").click().run()
    no_exception(at)
    b = at.session_state["setup_B"]
    assert b.tyres.rear == "190/50 ZR17"
    assert mass_properties(b).rear_wheel_radius == pytest.approx(parse_tyre_code("190/50-17").radius)
    assert b.published.rear_rolling_radius == 0.316   # the thesis's Table 5 value stays
    assert b.section_radius == pytest.approx(0.095)
    assert at.session_state["setup_A"].tyres.rear == "180/55 ZR17"


def test_invalid_code_cannot_be_applied():
    # The page keeps showing the last valid tyre; applying it as if typed said "applied" in green.
    at = app("pages/tyre.py")
    at.text_input(key="tyre_code").set_value("190/50 ZR17").run()
    at.text_input(key="tyre_code").set_value("190/50").run()
    no_exception(at)
    for which in ("A", "B"):
        assert at.button(key=f"tyre_apply_{which}").disabled
    assert at.session_state["setup_B"].tyres.rear == "180/55 ZR17"
    assert not at.success
    assert any("no valid size code" in c.value for c in at.caption)
    at.text_input(key="tyre_code").set_value("190/50 ZR17").run()
    assert not at.button(key="tyre_apply_B").disabled
