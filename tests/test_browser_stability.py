"""A real browser on the Stability page (issue 12): Debian's headless Chromium against the app.

Screenshots at 1440, 800 and 390 px go to artifacts/screenshots/stability-*.png.
"""

import pytest

from tests.browser import (ARTIFACTS, MARK_JS, REDRAWN_JS, chart_data, open_page, press_and_wait, settle,
                           slider)

ERRORS = '[data-testid="stException"], [data-testid="stAlertContentError"]'


def _titles_overlap(pg) -> list:
    """Pairs of chart text boxes (titles, subplot titles, annotations, legend) that overlap."""
    return pg.evaluate("""() => {
      const out = [];
      document.querySelectorAll('.js-plotly-plot').forEach((g, n) => {
        const boxes = Array.from(g.querySelectorAll('.gtitle, .annotation-text, .legendtext, text[class*="title"]'))
          .map(e => [e.textContent, e.getBoundingClientRect()]).filter(([t, r]) => t && r.width > 0);
        for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
          const [ta, a] = boxes[i], [tb, b] = boxes[j];
          if (a.left < b.right - 1 && b.left < a.right - 1 && a.top < b.bottom - 1 && b.top < a.bottom - 1)
            out.push([n, ta, tb]);
        }
      });
      return out;
    }""")


def _cut_off(pg) -> list:
    """Chart text that sticks out of its chart, or out of the page to the right."""
    return pg.evaluate("""() => {
      const out = [], width = document.documentElement.clientWidth;
      document.querySelectorAll('.js-plotly-plot').forEach((g) => {
        const box = g.getBoundingClientRect();
        g.querySelectorAll('.gtitle, .annotation-text, .legendtext, text[class*="title"], .xtick text, .ytick text')
          .forEach(e => {
          const r = e.getBoundingClientRect();
          if (r.width && (r.left < box.left - 1 || r.right > box.right + 1 || r.right > width + 1))
            out.push(e.textContent);
        });
      });
      return out;
    }""")


VIEWS = [("locus", None, "Critical speeds and damping"), ("shapes", "Mode shapes", "Weave (about 0.5-4 Hz)"),
         ("response", "Response to a push on the handlebar", "That is countersteering")]


def _check(pg) -> None:
    assert pg.locator(ERRORS).count() == 0 and "Traceback" not in pg.content()
    assert pg.locator(".js-plotly-plot").count() == 1
    words = pg.locator('[data-testid="stMain"]').inner_text().lower().split()
    assert "nan" not in words and "none" not in words
    assert _titles_overlap(pg) == []
    assert _cut_off(pg) == []


@pytest.mark.parametrize("width", [1440, 800, 390])
def test_page_renders_at_width(browser, width):
    url, b = browser
    # Streamlit scrolls its main area, not the document: a tall window shows the whole page
    ctx = b.new_context(viewport={"width": width, "height": 3000 if width < 800 else 2200})
    pg = ctx.new_page()
    open_page(pg, url, "stability", 1)
    for name, radio, text in VIEWS:
        if radio:
            pg.evaluate(MARK_JS)
            pg.locator('[data-testid="stRadio"]').get_by_text(radio, exact=True).click()
            pg.wait_for_function(REDRAWN_JS, timeout=60000)
            settle(pg)
        assert text in pg.locator('[data-testid="stMain"]').inner_text()
        _check(pg)
        pg.screenshot(path=str(ARTIFACTS / f"stability-{name}-{width}.png"), full_page=True)
    ctx.close()


def test_slider_redraws_the_locus_and_bicycle_view(browser):
    url, b = browser
    ctx = b.new_context(viewport={"width": 1440, "height": 2200})
    pg = ctx.new_page()
    open_page(pg, url, "stability", 1)
    before = chart_data(pg, 0)
    press_and_wait(pg, slider(pg, "Steering damper, N m s/rad (A)"), "ArrowRight")
    assert chart_data(pg, 0) != before and pg.locator(ERRORS).count() == 0
    pg.get_by_text("Benchmark bicycle (no setup)").click()
    pg.wait_for_function("() => document.body.innerText.includes('benchmark bicycle\\'s 25 parameters')",
                         timeout=60000)
    settle(pg)
    _check(pg)
    assert pg.locator('input[type="range"][aria-label="Caster angle, deg (A)"]').is_disabled()
    pg.screenshot(path=str(ARTIFACTS / "stability-bicycle-1440.png"), full_page=True)
    ctx.close()
