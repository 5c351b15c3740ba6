"""A real browser: the Lap time and Braking pages in Debian's headless Chromium (issue 13).

Screenshots at 1440, 800 and 390 px go to artifacts/screenshots/ (lap_*.png, braking_*.png).
"""

import pytest

from tests.browser import ARTIFACTS, ROOT, chart_data, open_page, press_and_wait, settle, slider

ERRORS = '[data-testid="stException"], [data-testid="stAlertContentError"]'
WIDTHS = (1440, 800, 390)

# For every chart: titles and legend entries that stick out of the chart, and titles that overlap.
LAYOUT_JS = """() => Array.from(document.querySelectorAll('.js-plotly-plot')).map((g, i) => {
  const box = g.getBoundingClientRect();
  const rects = (sel) => Array.from(g.querySelectorAll(sel)).filter(t => t.textContent.trim())
    .map(t => [t.textContent, t.getBoundingClientRect()]);
  const titles = rects('.infolayer .gtitle, .infolayer .annotation-text, .infolayer .g-xtitle, .infolayer .g-ytitle');
  const out = titles.concat(rects('.legendtext')).filter(([_, r]) => r.left < box.left - 1 ||
    r.right > box.right + 1 || r.top < box.top - 1 || r.bottom > box.bottom + 1).map(([s]) => s);
  const overlaps = [];
  for (let a = 0; a < titles.length; a++) for (let b = a + 1; b < titles.length; b++) {
    const [s1, r1] = titles[a], [s2, r2] = titles[b];
    if (r1.left < r2.right && r2.left < r1.right && r1.top < r2.bottom && r2.top < r1.bottom) overlaps.push([s1, s2]);
  }
  return {chart: i, out, overlaps};
})"""


def new_page(browser, width: int):
    url, b = browser
    # Tall enough for the whole page: Streamlit scrolls its main area, not the document.
    ctx = b.new_context(viewport={"width": width, "height": 4400 if width < 800 else 2600})
    return url, ctx, ctx.new_page()


def check_layout(pg) -> None:
    assert pg.locator(ERRORS).count() == 0
    assert "Traceback" not in pg.content()
    for chart in pg.evaluate(LAYOUT_JS):
        assert chart["out"] == [] and chart["overlaps"] == [], chart


@pytest.mark.parametrize("width", WIDTHS)
def test_lap_page_at_each_width(browser, width):
    url, ctx, pg = new_page(browser, width)
    try:
        open_page(pg, url, "laptime", 2)
        check_layout(pg)
        assert pg.get_by_text("TUMFTM racetrack-database").count() == 1
        pg.screenshot(path=str(ARTIFACTS / f"lap_{width}.png"))
        pg.locator(".js-plotly-plot").nth(1).screenshot(path=str(ARTIFACTS / f"lap_speed_map_{width}.png"))
        for view, name, trace in (("map: what limits the speed", "limit", "lean limit"),
                                  ("g-g diagram", "gg", "A: lap points")):
            pg.get_by_text(view).click()
            pg.wait_for_function(f"""() => Array.from(document.querySelectorAll('.js-plotly-plot')).some(
                g => g._fullData && g._fullData.some(t => t.name === {trace!r}))""", timeout=60000)
            settle(pg)
            check_layout(pg)
            pg.locator(".js-plotly-plot").nth(1).screenshot(path=str(ARTIFACTS / f"lap_{name}_{width}.png"))
    finally:
        ctx.close()


@pytest.mark.parametrize("width", WIDTHS)
def test_braking_page_at_each_width(browser, width):
    url, ctx, pg = new_page(browser, width)
    try:
        open_page(pg, url, "braking", 1)
        check_layout(pg)
        pg.screenshot(path=str(ARTIFACTS / f"braking_{width}.png"))
    finally:
        ctx.close()


def test_lap_slider_redraws_the_charts_and_an_uploaded_track_runs(browser):
    url, ctx, pg = new_page(browser, 1440)
    try:
        open_page(pg, url, "laptime", 2)
        before = chart_data(pg, 0)
        press_and_wait(pg, slider(pg, "Rear sprocket (A)"), "ArrowRight")
        assert chart_data(pg, 0) != before
        check_layout(pg)
        pg.get_by_text("Overlay setup B on A").click()
        pg.wait_for_function("""() => Array.from(document.querySelectorAll('.js-plotly-plot')).some(
            g => g._fullData && g._fullData.some(t => t.name === 'B - A time'))""", timeout=60000)
        settle(pg)
        check_layout(pg)
        pg.screenshot(path=str(ARTIFACTS / "lap_compare_1440.png"))
        pg.locator('[data-testid="stSelectbox"]').first.click()
        pg.get_by_role("option", name="Your own track (CSV upload)").click()
        settle(pg)
        pg.locator('[data-testid="stFileUploader"] input[type="file"]').set_input_files(
            str(ROOT / "motodyn_core/data/tracks/BrandsHatch.csv"))
        pg.get_by_text("Your track BrandsHatch:").wait_for(timeout=60000)
        settle(pg)
        check_layout(pg)
        assert pg.locator(".js-plotly-plot").count() == 2
        pg.screenshot(path=str(ARTIFACTS / "lap_upload_1440.png"))
    finally:
        ctx.close()
