"""Page latency in a real browser: key press on a slider until the last chart has re-rendered."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
import urllib.request

from tests.browser import ARGS, LAST_REDRAW_JS, MARK_JS, REDRAWN_JS, free_port, require_chromium, settle, streamlit_server

# Baseline page: stamps the time just before the key press and keeps the time of the last DOM change
# in its text, the moment the text finished re-rendering.
ARM_JS = """() => {
  const root = document.querySelector('[data-testid="stMain"]') || document.body;
  window.__last = 0; window.__t0 = performance.now();
  if (window.__obs) window.__obs.disconnect();
  window.__obs = new MutationObserver((records) => {
    if (records.some(r => (r.target.nodeType === 1 ? r.target : r.target.parentElement)
                           ?.closest('[data-testid="stMarkdown"]'))) window.__last = performance.now();
  });
  window.__obs.observe(root, {subtree: true, childList: true, attributes: true, characterData: true});
}"""
READ_JS = "() => { window.__obs.disconnect(); return window.__last - window.__t0; }"
T0_JS = "() => { window.__t0 = performance.now(); }"

#: (page path, slider label, charts on the page) measured against the baseline.
PAGES = [("acceleration", "Front sprocket (A)", 1), ("gearing", "Rear sprocket (A)", 2),
         ("cornering", "Roll angle (deg)", 4), ("errata", "Roll angle (deg)", 1)]


def _measure(page, label: str, presses: int, charts: bool) -> float:
    """Median seconds from a key press on the slider to the end of the last redraw.

    On chart pages the end is the latest ``data-rendered-at`` stamp among the charts
    redrawn by the press (motodyn_ui.plot stamps it when ``Plotly.react`` has finished),
    read once the page has been quiet for half a second.
    """
    sl = page.locator(f'input[type="range"][aria-label="{label}"]').first
    out = []
    for i in range(presses):
        sl.focus()
        if charts:
            page.evaluate(MARK_JS)
            page.evaluate(T0_JS)
        else:
            page.evaluate(ARM_JS)
        sl.press("ArrowLeft" if i % 2 == 0 else "ArrowRight")
        page.wait_for_function(REDRAWN_JS if charts else "() => window.__last > 0", timeout=60000)
        settle(page, quiet_ms=500)
        end = page.evaluate(LAST_REDRAW_JS) - page.evaluate("() => window.__t0") if charts else page.evaluate(READ_JS)
        out.append(end / 1000)
    return statistics.median(out)


def page_latencies(p, presses: int):
    """Median latency of the baseline page and of each page [s], measured in one run."""
    browser = p.chromium.launch(executable_path=require_chromium(), args=ARGS, headless=True)
    try:
        ctx = browser.new_context(viewport={"width": 1500, "height": 1100})
        page = ctx.new_page()
        results = {}
        with streamlit_server("bench/empty_page.py") as (base_url, _), streamlit_server() as (url, _):
            def baseline():
                page.goto(base_url)
                page.wait_for_selector('input[type="range"]')
                settle(page)
                return _measure(page, "Baseline slider", presses, charts=False)

            base = [baseline()]
            for path, label, n in PAGES:
                page.goto(f"{url}/{path}")
                page.wait_for_function(f"document.querySelectorAll('.js-plotly-plot').length >= {n}",
                                       timeout=60000)
                settle(page)
                results[path] = _measure(page, label, presses, charts=True)
            base.append(baseline())   # before and after: the machine's load may drift
        return statistics.mean(base), results
    finally:
        browser.close()


def cold_start(p) -> float:
    """Seconds from ``streamlit run`` to the home page rendered in the browser."""
    browser = p.chromium.launch(executable_path=require_chromium(), args=ARGS, headless=True)
    port = free_port()
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "streamlit", "run", "app.py", "--server.headless", "true",
                             "--server.address", "127.0.0.1", "--server.port", str(port),
                             "--browser.gatherUsageStats", "false"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        url = f"http://127.0.0.1:{port}"
        while True:
            try:
                with urllib.request.urlopen(f"{url}/_stcore/health", timeout=1):
                    break
            except OSError:
                time.sleep(0.05)
        page = browser.new_page()
        page.goto(url)
        page.get_by_text("Setup A:").first.wait_for(timeout=60000)
        settle(page, quiet_ms=300)
        return time.perf_counter() - t0 - 0.3
    finally:
        import os
        import signal
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(10)
        browser.close()
