"""Page latency in a real browser: a key press on a slider until the page stops changing.

What a user waits for is the page at rest, not the first chart redrawn: after the press, every DOM
change anywhere in the document is time-stamped, and the latency is the time of the last change
before the page stayed quiet (no change for ``QUIET_MS``, the script idle, nothing stale). Every
slider of every page is measured, against the same measure on a baseline page (one slider, one
line of text), alternately before and after the pages because the machine's load drifts.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
import urllib.request

from bench.browser import ARGS, free_port, require_chromium, settle, streamlit_server

#: How long the page must stay unchanged to count as at rest. [ms]
QUIET_MS = 600

# Stamps the press time and, from then on, the time of every DOM change in the whole document.
ARM_JS = """() => {
  window.__t0 = performance.now(); window.__last = 0;
  if (window.__obs) window.__obs.disconnect();
  window.__obs = new MutationObserver(() => { window.__last = performance.now(); });
  window.__obs.observe(document.body, {subtree: true, childList: true, attributes: true, characterData: true});
}"""
# Resolves with (last change - press) once the page has been at rest for `quiet` ms.
REST_JS = """([quiet, timeout]) => new Promise((resolve, reject) => {
  const tick = () => {
    const now = performance.now();
    const busy = document.querySelector('[data-testid="stStatusWidget"]') ||
                 document.querySelector('[data-stale="true"]');
    if (window.__last > 0 && !busy && now - window.__last >= quiet) {
      window.__obs.disconnect(); resolve(window.__last - window.__t0);
    } else if (now - window.__t0 > timeout) { window.__obs.disconnect(); reject(new Error('never at rest')); }
    else setTimeout(tick, 10);
  };
  tick();
})"""
SLIDERS_JS = """() => Array.from(document.querySelectorAll('[data-testid="stMain"] input[type="range"]'))
  .filter(e => !e.disabled).map(e => e.getAttribute('aria-label'))"""

#: Pages measured (path, charts to wait for on arrival).
PAGES = [("acceleration", 1), ("gearing", 1), ("cornering", 1), ("errata", 1), ("stability", 1), ("laptime", 2),
         ("braking", 1)]


def _rest_after_presses(page, label: str, presses: int) -> float:
    """Median seconds from a key press on the slider ``label`` until the page is at rest."""
    sl = page.locator(f'input[type="range"][aria-label="{label}"]').first
    out = []
    for i in range(presses):
        sl.focus()
        settle(page, quiet_ms=200)
        # A press at the end of the range changes nothing: step inwards there, else alternate.
        value, lo, hi = (float(sl.get_attribute(a) or 0) for a in ("value", "min", "max"))
        key = "ArrowRight" if value <= lo else "ArrowLeft" if value >= hi else \
            ("ArrowLeft" if i % 2 == 0 else "ArrowRight")
        page.evaluate(ARM_JS)
        sl.press(key)
        out.append(page.evaluate(REST_JS, [QUIET_MS, 60000]) / 1000)
    return statistics.median(out)


def settle_latencies(p, presses: int, pages=None):
    """Median time to rest of the baseline page and of every slider of every page [s], in one run.

    Returns
    -------
    (float, dict)
        The baseline's latency, and ``{(page, slider label): latency}``.
    """
    browser = p.chromium.launch(executable_path=require_chromium(), args=ARGS, headless=True)
    try:
        page = browser.new_context(viewport={"width": 1500, "height": 1100}).new_page()
        results = {}
        with streamlit_server("bench/empty_page.py") as (base_url, _), streamlit_server() as (url, _):
            def baseline():
                page.goto(base_url)
                page.wait_for_selector('input[type="range"]')
                settle(page)
                return _rest_after_presses(page, "Baseline slider", presses)

            base = [baseline()]
            for path, charts in pages or PAGES:
                page.goto(f"{url}/{path}")
                page.wait_for_function(f"document.querySelectorAll('.js-plotly-plot').length >= {charts}",
                                       timeout=60000)
                settle(page)
                for label in page.evaluate(SLIDERS_JS):
                    results[(path, label)] = _rest_after_presses(page, label, presses)
            base.append(baseline())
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
