"""Browser-test helpers on top of the shared plumbing in bench/browser.py (server, Chromium, settling)."""

from __future__ import annotations

from bench.browser import (ARGS, ARTIFACTS, CHROMIUM, QUIET_JS, ROOT, free_port, launch,  # noqa: F401
                           require_chromium, settle, streamlit_server)

# Notes how often each chart has been drawn (motodyn_ui.plot counts its redraws in data-renders).
MARK_JS = "() => document.querySelectorAll('.motodyn-chart').forEach(g => { g.__motodynSeen = Number(g.dataset.renders); })"
# True once a chart was redrawn since MARK_JS, or a new one was drawn.
REDRAWN_JS = """() => Array.from(document.querySelectorAll('.motodyn-chart'))
  .some(g => Number(g.dataset.renders) > (g.__motodynSeen === undefined ? 0 : g.__motodynSeen))"""
# performance.now() of the latest redraw since MARK_JS, 0 if none.
LAST_REDRAW_JS = """() => Math.max(0, ...Array.from(document.querySelectorAll('.motodyn-chart'))
  .filter(g => Number(g.dataset.renders) > (g.__motodynSeen === undefined ? 0 : g.__motodynSeen))
  .map(g => Number(g.dataset.renderedAt)))"""


def press_and_wait(page, locator, key: str, timeout_ms: int = 60000) -> None:
    """Press a key on a widget and wait until a chart was redrawn and the page settled."""
    page.evaluate(MARK_JS)
    locator.focus()
    locator.press(key)
    page.wait_for_function(REDRAWN_JS, timeout=timeout_ms)
    settle(page)


def open_page(page, url: str, path: str, charts: int = 0) -> None:
    page.goto(f"{url}/{path}")
    page.wait_for_selector('[data-testid="stApp"]')
    if charts:
        page.wait_for_function(f"document.querySelectorAll('.js-plotly-plot').length >= {charts}",
                               timeout=60000)
    settle(page)


def slider(page, label: str):
    return page.locator(f'input[type="range"][aria-label="{label}"], '
                        f'[role="slider"][aria-label="{label}"]').first


def chart_data(page, index: int = 0):
    """The Plotly data of the index-th chart on the page (first trace's y)."""
    return page.evaluate(f"""() => {{
      const g = document.querySelectorAll('.js-plotly-plot')[{index}];
      return g && g._fullData ? g._fullData.map(t => Array.from(t.y || [])) : null;
    }}""")
