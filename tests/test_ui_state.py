"""AppTest: sliders bound to setup fields follow the setup; Streamlit internals motodyn relies on (issue 14)."""

import dataclasses

from motodyn_core import ducati_848
from tests.conftest import ROOT, app, no_exception, move


def _with(which_setup, **sections):
    return dataclasses.replace(which_setup, **{k: dataclasses.replace(getattr(which_setup, k), **v)
                                               for k, v in sections.items()})


def test_bound_slider_shows_a_value_outside_its_usual_range():
    # A 900 kg rear frame on the 150-400 kg slider was shown as 400.
    at = app("pages/acceleration.py")
    at.session_state["setup_A"] = _with(ducati_848(), chassis={"rear_mass": 900.0})
    at.session_state["rev_A"] += 1
    at.run()
    no_exception(at)
    s = at.slider(key="acc_mass.A")
    assert s.value == 900.0 and s.max == 900.0 and s.min == 150.0
    assert at.slider(key="acc_front.A").value == 15 and at.slider(key="acc_front.A").max == 18
    # Moving it back inside the usual range narrows the range again, and edits the setup.
    s.set_value(300.0).run()
    no_exception(at)
    assert at.session_state["setup_A"].chassis.rear_mass == 300.0
    assert at.slider(key="acc_mass.A").max == 400.0


def test_start_gear_follows_the_gear_count():
    # Start gear 3, then a two-gear setup: StreamlitValueAboveMaxError, controls lost until a reload.
    at = app("pages/acceleration.py")
    at.slider(key="acc_gear").set_value(3).run()
    at.session_state["setup_A"] = _with(ducati_848(), transmission={"gears": ((37, 15), (30, 17))})
    at.session_state["rev_A"] += 1
    at.run()
    no_exception(at)
    gear = at.slider(key="acc_gear")
    assert gear.value == 2 and gear.max == 2
    assert not at.error


def test_slider_edit_names_the_setup_edited():
    at = app("app.py")
    at.switch_page("pages/acceleration.py").run()
    at.slider(key="acc_front.A").set_value(14).run()
    no_exception(at)
    a = at.session_state["setup_A"]
    assert a.transmission.front_sprocket == 14 and a.name == "Ducati 848 (thesis) (edited)"
    move(at, "slider", "acc_front.A", 16)   # a partial rerun: the sidebar kept (tests.conftest.move)
    assert at.session_state["setup_A"].name == "Ducati 848 (thesis) (edited)"     # once, not twice
    assert at.session_state["setup_B"].name == "Ducati 848 (thesis)"
    assert "**A**: Ducati 848 (thesis) (edited)" in " ".join(c.value for c in at.sidebar.caption)


def test_edited_name_stays_within_the_name_limit():
    from motodyn_ui.state import edited_name
    name = edited_name("x" * 80)
    assert len(name) == 80 and name.endswith(" (edited)")
    assert edited_name(name) == name


def test_pages_directory_flag_that_page_py_clears_still_exists_and_means_what_it_did():
    # motodyn_ui.page._through_entry_point clears PagesManager.uses_pages_directory, a private
    # Streamlit class attribute (1.68), so that a page URL reaches app.py on a fresh server. If a
    # Streamlit upgrade renames it or changes what sets it, this fails instead of the page
    # silently losing its sidebar.
    from streamlit.runtime.pages_manager import PagesManager
    saved = PagesManager.uses_pages_directory
    try:
        assert hasattr(PagesManager, "uses_pages_directory")
        PagesManager.uses_pages_directory = None
        PagesManager(str(ROOT / "app.py"))                  # the project has a pages/ folder
        assert PagesManager.uses_pages_directory is True
        import streamlit as st
        st.navigation([st.Page(str(ROOT / "pages" / "home.py"))])   # what app.py's first run does
        assert PagesManager.uses_pages_directory is False
    finally:
        PagesManager.uses_pages_directory = saved
