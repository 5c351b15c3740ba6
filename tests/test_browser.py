"""A real browser: Debian's headless Chromium against the app on 127.0.0.1 (issue 5).

Screenshots of every page go to artifacts/screenshots/.
"""

import json

import pytest

from motodyn_core import ducati_848, setup_to_json
from motodyn_ui.state import decode_setup, encode_setup
from tests.browser import ARTIFACTS, chart_data, open_page, press_and_wait, settle, slider, streamlit_server

PAGES = [("", "home", 0), ("tyre", "tyre", 1), ("acceleration", "acceleration", 1), ("gearing", "gearing", 2),
         ("cornering", "cornering", 4), ("setups", "setups", 0), ("errata", "errata", 1)]
ERRORS = '[data-testid="stException"], [data-testid="stAlertContentError"]'


@pytest.fixture
def page(browser):
    url, b = browser
    ctx = b.new_context(viewport={"width": 1500, "height": 1100}, accept_downloads=True)
    pg = ctx.new_page()
    yield url, pg
    ctx.close()


@pytest.mark.parametrize("path, name, charts", PAGES)
def test_page_loads_without_error(page, path, name, charts):
    url, pg = page
    open_page(pg, url, path, charts)
    assert pg.locator(ERRORS).count() == 0
    assert pg.locator(".js-plotly-plot").count() >= charts
    assert "Traceback" not in pg.content()
    pg.screenshot(path=str(ARTIFACTS / f"{name}.png"), full_page=True)


@pytest.mark.parametrize("path, label, charts", [("acceleration", "Front sprocket (A)", 1),
                                                 ("cornering", "Roll angle (deg)", 4),
                                                 ("gearing", "Rear sprocket (A)", 2)])
def test_slider_press_rerenders_chart(page, path, label, charts):
    url, pg = page
    open_page(pg, url, path, charts)
    before = chart_data(pg, 0)
    press_and_wait(pg, slider(pg, label), "ArrowLeft")
    after = chart_data(pg, 0)
    assert after != before
    assert pg.locator(ERRORS).count() == 0


def test_chart_is_redrawn_in_place_and_freed_when_replaced(page):
    url, pg = page
    open_page(pg, url, "acceleration", 1)
    pg.evaluate("() => { document.querySelector('.motodyn-chart').__tag = 'fig20'; }")
    press_and_wait(pg, slider(pg, "Front sprocket (A)"), "ArrowLeft")
    same = pg.evaluate("""() => { const g = document.querySelector('.motodyn-chart');
                                  return [g.__tag, Number(g.dataset.renders)]; }""")
    assert same == ["fig20", 2]        # the same div, drawn twice: updated, not remounted
    pg.evaluate("() => { window.__fig20 = document.querySelector('.motodyn-chart'); }")
    pg.get_by_text("Figure 21: the same run in two gears").click()
    pg.wait_for_function("() => !window.__fig20.isConnected && !window.__fig20._fullLayout", timeout=30000)
    settle(pg)
    assert pg.locator(".js-plotly-plot").count() == 1 and pg.locator(ERRORS).count() == 0


# Tall viewports, so that a screenshot holds the whole page (Streamlit scrolls inside its main area).
WIDTHS = [(1440, 2400), (800, 4200), (390, 5000)]
# Bounding boxes of every chart's subplot titles and main title, and of its plot area: what must not collide.
TITLES_JS = """() => Array.from(document.querySelectorAll('.js-plotly-plot')).map(g => {
  const box = g.getBoundingClientRect();
  const titles = Array.from(g.querySelectorAll('.annotation-text, .gtitle'))
    .map(t => { const r = t.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom, t.textContent]; })
    .filter(r => r[2] > r[0]);
  const panels = Array.from(g.querySelectorAll('.subplot .bg, .nsewdrag'))
    .map(p => { const r = p.getBoundingClientRect(); return [r.width, r.height]; });
  return {width: box.width, left: box.left, right: box.right, titles, panels};
})"""


def _collide(a, b) -> bool:
    return min(a[2], b[2]) - max(a[0], b[0]) > 1 and min(a[3], b[3]) - max(a[1], b[1]) > 1


@pytest.mark.parametrize("width, height", WIDTHS, ids=[str(w[0]) for w in WIDTHS])
@pytest.mark.parametrize("path, name, charts", [p for p in PAGES if p[2]], ids=[p[1] for p in PAGES if p[2]])
def test_charts_read_at_every_width(browser, path, name, charts, width, height):
    # Screenshots of every chart page at a desktop, a laptop beside a sidebar, and a phone width.
    url, b = browser
    ctx = b.new_context(viewport={"width": width, "height": height})
    pg = ctx.new_page()
    try:
        open_page(pg, url, path, charts)
        pg.screenshot(path=str(ARTIFACTS / f"{name}-{width}.png"), full_page=True)
        assert pg.locator(ERRORS).count() == 0
        for chart in pg.evaluate(TITLES_JS):
            titles = chart["titles"]
            for i, t in enumerate(titles):
                assert t[0] >= chart["left"] - 1 and t[2] <= chart["right"] + 1, (name, width, t[4])
                for u in titles[i + 1:]:
                    assert not _collide(t, u), (name, width, t[4], u[4])
            # Every panel at least 150 px each way (six panels in 326 px were about 90 px wide).
            assert all(w >= 150 and h >= 150 for w, h in chart["panels"]), (name, width, chart["panels"])
    finally:
        ctx.close()


def test_plotly_bundle_is_served_where_plot_py_says(browser):
    # plot.BUNDLE_URL is Streamlit's component file URL, not a public API: an upgrade that moves it fails here.
    import urllib.request

    from plotly.offline import get_plotlyjs_version

    from motodyn_ui import plot

    url, _ = browser
    with urllib.request.urlopen(f"{url}/{plot.BUNDLE_URL}", timeout=30) as r:
        head = r.read(4000).decode("utf-8", "replace")
    assert f"plotly.js v{get_plotlyjs_version()}" in head


def test_csv_download(page):
    url, pg = page
    open_page(pg, url, "acceleration", 1)
    with pg.expect_download() as dl:
        pg.get_by_text("Download run A (CSV)").click()
    d = dl.value
    assert d.suggested_filename == "motodyn_acceleration_corrected_A_ducati-848-thesis.csv"
    lines = open(d.path()).read().splitlines()
    assert lines[0].startswith("time_s,speed_kmh,acceleration_ms2") and len(lines) == 3002


def test_setup_upload_bad_then_good(page, tmp_path):
    url, pg = page
    open_page(pg, url, "setups")
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "vehicle": NaN}')
    pg.locator('[data-testid="stFileUploaderDropzoneInput"]').last.set_input_files(str(bad))
    settle(pg)
    assert "was not loaded into setup B" in pg.locator('[data-testid="stAlertContentError"]').first.inner_text()
    good = tmp_path / "good.json"
    d = json.loads(setup_to_json(ducati_848()))
    d["name"] = "Lighter 848"
    d["chassis"]["rear_mass"] = 200.0
    good.write_text(json.dumps(d))
    pg.locator('[data-testid="stFileUploaderDropzoneInput"]').last.set_input_files(str(good))
    settle(pg)
    assert "good.json loaded into setup B" in pg.content()
    assert "Lighter 848" in pg.content()
    pg.screenshot(path=str(ARTIFACTS / "setups-after-upload.png"), full_page=True)


def _renders(pg) -> list:
    return pg.evaluate("() => Array.from(document.querySelectorAll('.motodyn-chart')).map(d => Number(d.dataset.renders))")


def _setup_in_address(pg, which: str = "a"):
    from urllib.parse import parse_qs, urlparse
    return decode_setup(parse_qs(urlparse(pg.url).query)[which][0])


def test_a_control_reruns_only_what_it_changes(page):
    # Issue 14, section 7: a slider reruns only the fragments that show its change (motodyn_ui.state.rerun_only).
    # The rest of the page stays as it was, with every control, and the sidebar, the address and a reload
    # follow every edit.
    url, pg = page
    preset = ducati_848().transmission
    open_page(pg, url, "gearing", 2)
    rear = slider(pg, "Rear sprocket (A)")
    press_and_wait(pg, rear, "ArrowLeft")            # the first edit renames the setup: the whole page reruns
    side = pg.locator('[data-testid="stSidebarUserContent"]')
    assert "A: Ducati 848 (thesis) (edited)" in side.inner_text().replace("\n", " ").replace("**", "")
    before = _renders(pg)
    press_and_wait(pg, rear, "ArrowLeft")            # a partial rerun
    assert _renders(pg) == [before[0] + 1, before[1]]   # the gear chart redrawn, the sprocket grid left
    assert _setup_in_address(pg).transmission.rear_sprocket == preset.rear_sprocket - 2
    text = pg.locator('[data-testid="stMain"]').inner_text()
    assert f"Sprocket changes from {preset.front_sprocket}/{preset.rear_sprocket - 2}" in text
    assert pg.locator('[data-testid="stMain"] input[type="range"]').count() == 7 and "Sprocket grid" in text
    assert "(edited)" in side.inner_text()
    before = _renders(pg)
    press_and_wait(pg, slider(pg, "Primary ratio (A)"), "ArrowLeft")
    assert _renders(pg) == [before[0] + 1, before[1] + 1]   # the primary ratio changes the grid too
    assert _setup_in_address(pg).transmission.primary_ratio == pytest.approx(preset.primary_ratio - 0.01)
    pg.reload()
    pg.wait_for_function("document.querySelectorAll('.js-plotly-plot').length >= 2", timeout=60000)
    settle(pg)
    assert f"Sprocket changes from {preset.front_sprocket}/{preset.rear_sprocket - 2}" in \
        pg.locator('[data-testid="stMain"]').inner_text()

    open_page(pg, url, "cornering", 4)
    caster = slider(pg, "Caster angle, deg (A)")
    press_and_wait(pg, caster, "ArrowLeft")
    before = _renders(pg)
    press_and_wait(pg, caster, "ArrowLeft")
    # The turn and the roll sweep follow the caster; the roll angle charts, drawn at the CG height to the
    # millimetre, do not change.
    assert _renders(pg) == [before[0] + 1, before[1] + 1, before[2], before[3]]
    press_and_wait(pg, slider(pg, "Rear frame CG height h_r, m (A)"), "ArrowRight")
    assert _renders(pg) == [before[0] + 2, before[1] + 2, before[2] + 1, before[3] + 1]
    assert pg.locator('[data-testid="stMain"] input[type="range"]').count() == 9
    assert pg.locator(ERRORS).count() == 0


def test_link_reproduces_a_setup(page):
    import dataclasses
    url, pg = page
    s = ducati_848()
    s = dataclasses.replace(s, name="Linked 848", chassis=dataclasses.replace(s.chassis, rear_mass=300.0))
    pg.goto(f"{url}/?a={encode_setup(s)}")
    pg.wait_for_selector('[data-testid="stApp"]')
    settle(pg)
    assert "Linked 848" in pg.content()
    assert pg.locator(ERRORS).count() == 0


def test_deep_link_to_a_fresh_server_goes_through_the_entry_point(browser):
    # The first request a new server gets is a page URL (a shared link after a restart):
    # it must still get app.py's navigation and sidebar, not the page file alone.
    _, b = browser
    with streamlit_server() as (url, _):
        ctx = b.new_context(viewport={"width": 1500, "height": 1100})
        pg = ctx.new_page()
        pg.goto(f"{url}/gearing")
        pg.get_by_text("Sliders edit setup").wait_for(timeout=60000)
        settle(pg)
        assert pg.locator("h1").first.inner_text() == "Gearing"
        assert "Tyre calculator" in pg.locator('[data-testid="stSidebarNav"]').inner_text()
        assert pg.locator(ERRORS).count() == 0
        ctx.close()

