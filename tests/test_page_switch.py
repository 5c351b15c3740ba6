"""One session across pages: values set on one page are still there after visiting others."""

from motodyn_core import ducati_848

from tests.conftest import app, no_exception, move


def test_values_survive_page_switches():
    at = app("app.py")
    at.switch_page("pages/acceleration.py").run()
    no_exception(at)
    at.slider(key="acc_rear.A").set_value(42).run()
    at.radio(key="acc_variant").set_value("published").run()
    at.switch_page("pages/cornering.py").run()
    no_exception(at)
    move(at, "slider", "turn_roll", 40.0)
    at.switch_page("pages/gearing.py").run()
    no_exception(at)
    at.switch_page("pages/acceleration.py").run()
    no_exception(at)
    # The setup change, the page's own control and another page's control all survive.
    assert at.session_state["setup_A"].transmission.rear_sprocket == 42
    assert at.slider(key="acc_rear.A").value == 42
    assert at.radio(key="acc_variant").value == "published"
    at.switch_page("pages/cornering.py").run()
    assert at.slider(key="turn_roll").value == 40.0
    assert at.session_state["setup_B"] == ducati_848()
