"""A real browser on the setups and tyre pages, history and the address bar (issue 14, sections 3 and 5).

Screenshots at 1440, 800 and 390 px go to artifacts/screenshots/ (looked at by whoever changes these pages).
"""

import pytest

from tests.browser import ARTIFACTS, open_page, settle, slider

ERRORS = '[data-testid="stException"], [data-testid="stAlertContentError"]'


def _page(browser, width=1500, height=1100):
    url, b = browser
    ctx = b.new_context(viewport={"width": width, "height": height})
    return url, ctx, ctx.new_page()


def _nav(pg, name):
    pg.locator('[data-testid="stSidebarNav"]').get_by_text(name, exact=True).click()
    pg.wait_for_function(f"document.querySelector('h1') && document.querySelector('h1').innerText == {name!r}",
                         timeout=60000)
    settle(pg)


def test_back_takes_one_press_per_page(browser):
    # Each page used to add three history entries (the page, then setup a, then setup b in the
    # address); a slider edit added one more. motodyn_ui.state.replace_history and
    # sync_query_params keep it to one per page: this fails if a Streamlit upgrade changes either.
    url, ctx, pg = _page(browser)
    open_page(pg, url, "")
    pg.wait_for_function("window.location.search.includes('a=')", timeout=60000)
    start = pg.evaluate("history.length")
    for name in ("Tyre calculator", "Gearing", "Acceleration"):
        _nav(pg, name)
        pg.wait_for_function("window.location.search.includes('a=')", timeout=60000)
    assert pg.evaluate("history.length") == start + 3
    s = slider(pg, "Front sprocket (A)")
    s.focus()
    s.press("ArrowRight")
    pg.wait_for_function("document.body.innerText.includes('(edited)')", timeout=60000)
    settle(pg)
    assert pg.evaluate("history.length") == start + 3          # the edit rewrote the address in place
    for title in ("Gearing", "Tyre calculator", "motodyn"):
        pg.go_back()
        pg.wait_for_function(f"document.querySelector('h1') && document.querySelector('h1').innerText == {title!r}",
                             timeout=60000)
    # The session kept the edit, and the address carries it.
    assert "(edited)" in pg.locator('[data-testid="stSidebar"]').inner_text()
    ctx.close()


MASS_B = '[role="tabpanel"]:visible input[aria-label="Mass with rider (Table 5) [kg]"]'


def test_apply_to_setup_b_stays_on_tab_b(browser):
    url, ctx, pg = _page(browser)
    open_page(pg, url, "setups")
    pg.get_by_role("tab", name="Setup B").click()
    settle(pg)
    box = pg.locator(MASS_B)
    box.fill("250")
    box.press("Tab")
    pg.get_by_role("button", name="Apply to setup B").click()
    pg.get_by_text("Setup B updated.").wait_for(timeout=60000)
    settle(pg)
    assert pg.get_by_role("tab", name="Setup B").get_attribute("aria-selected") == "true"
    assert pg.get_by_text("Setup B updated.").is_visible()
    # A rejected value is reported under its field, in the field's words, and cleared from it.
    box = pg.locator(MASS_B)
    box.fill("")
    box.press("Tab")
    pg.get_by_role("button", name="Apply to setup B").click()
    pg.get_by_text("Mass with rider (Table 5) is empty", exact=False).wait_for(timeout=60000)
    settle(pg)
    assert pg.get_by_role("tab", name="Setup B").get_attribute("aria-selected") == "true"
    assert pg.locator(MASS_B).input_value() == "250"
    assert "published.mass" not in pg.content()
    ctx.close()


def test_tyre_apply_is_disabled_while_the_code_is_invalid(browser):
    url, ctx, pg = _page(browser)
    open_page(pg, url, "tyre", charts=1)
    box = pg.get_by_label("Tyre size code")
    box.fill("190/50")
    box.press("Enter")
    pg.get_by_text("no valid size code", exact=False).wait_for(timeout=60000)
    settle(pg)
    for which in ("A", "B"):
        assert pg.get_by_role("button", name=f"Apply to setup {which}").is_disabled()
    ctx.close()


@pytest.mark.parametrize("width", [1440, 800, 390])
@pytest.mark.parametrize("path, charts", [("setups", 2), ("tyre", 1)])
def test_screenshots_without_error_or_overflow(browser, path, charts, width):
    url, ctx, pg = _page(browser, width=width, height=900)
    open_page(pg, url, path, charts=charts)
    assert pg.locator(ERRORS).count() == 0
    # Nothing wider than the window: no horizontal scrolling, no element cut off at the right.
    assert pg.evaluate("document.documentElement.scrollWidth <= window.innerWidth + 1")
    # The app scrolls inside its main area, so a full-page screenshot stops at the window: grow the window.
    tall = pg.evaluate("document.querySelector('[data-testid=\"stMain\"]').scrollHeight")
    pg.set_viewport_size({"width": width, "height": min(max(tall, 900), 12000)})
    settle(pg)
    assert pg.locator(ERRORS).count() == 0
    pg.screenshot(path=str(ARTIFACTS / f"{path}-{width}.png"))
    ctx.close()
