"""Many sessions at once (issue 6): 8 browser sessions, one server, each with its own setup.

Each session opens the acceleration page with its own setup in the link and moves a slider for
SOAK_SECONDS (60 by default; MOTODYN_SOAK_SECONDS overrides). Every chart must show that session's
own setup and the numbers the core gives for it; no session may show an error; the server's
resident memory must stay bounded.
"""

import asyncio
import dataclasses
import os
import time

import pytest

from motodyn_core import ducati_848
from motodyn_core.rectilinear import simulate_corrected
from motodyn_ui.state import encode_setup
from tests.browser import ARGS, MARK_JS, QUIET_JS, REDRAWN_JS, require_chromium, streamlit_server

SESSIONS = 8
SOAK_SECONDS = float(os.environ.get("MOTODYN_SOAK_SECONDS", "60"))
#: Resident memory bound of the server after the soak (measured here: 216 MB warm, 307 MB after 60 s).
RSS_BOUND_MB = 600
#: Growth bound over the soak: caches are bounded, so memory must level off.
GROWTH_BOUND_MB = 250
ERRORS = '[data-testid="stException"], [data-testid="stAlertContentError"]'
LABEL = "Front sprocket (A)"


def rss_mb(pid: int) -> float:
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


def session_setup(i: int):
    s = ducati_848()
    return dataclasses.replace(s, name=f"session {i}", chassis=dataclasses.replace(s.chassis, rear_mass=200.0 + 15 * i))


def expected_max_kmh(i: int, front: int) -> float:
    s = session_setup(i)
    s = dataclasses.replace(s, transmission=dataclasses.replace(s.transmission, front_sprocket=front))
    return float(simulate_corrected(s).speed.max() * 3.6)


async def drive(browser, url: str, i: int, log: list) -> None:
    ctx = await browser.new_context(viewport={"width": 1400, "height": 1000})
    page = await ctx.new_page()
    await page.goto(f"{url}/acceleration?a={encode_setup(session_setup(i))}")
    await page.wait_for_function("document.querySelectorAll('.js-plotly-plot').length >= 1", timeout=90000)
    await page.evaluate(QUIET_JS, [400, 90000])
    slider = page.locator(f'input[type="range"][aria-label="{LABEL}"]').first
    presses = 0
    deadline = time.monotonic() + SOAK_SECONDS
    while time.monotonic() < deadline:
        await page.evaluate(MARK_JS)
        await slider.focus()
        await slider.press("ArrowLeft" if presses % 4 < 2 else "ArrowRight")
        presses += 1
        await page.wait_for_function(REDRAWN_JS, timeout=90000)
        await page.evaluate(QUIET_JS, [300, 90000])
        assert await page.locator(ERRORS).count() == 0, f"session {i} shows an error"
        front = int(await slider.input_value())
        names, top = await page.evaluate("""() => {
            const g = document.querySelector('.js-plotly-plot');
            const t = g._fullData[0];
            return [g._fullData.map(x => x.name), Math.max(...Array.from(t.y))];
        }""")
        assert any(f"session {i}" in n for n in names), (i, names)
        assert not any("session" in n and f"session {i}" not in n for n in names), (i, names)
        log.append((i, front, top))
    await ctx.close()


@pytest.mark.timeout(900)
def test_eight_sessions_at_once_keep_their_own_setups():
    from playwright.async_api import async_playwright

    async def main(url, pid):
        async with async_playwright() as p:
            browser = await p.chromium.launch(executable_path=require_chromium(), args=ARGS, headless=True)
            log: list = []
            # Warm up: the first session imports the UI libraries into the server; measure after that.
            warm = await browser.new_page()
            await warm.goto(f"{url}/acceleration")
            await warm.wait_for_function("document.querySelectorAll('.js-plotly-plot').length >= 1",
                                         timeout=90000)
            await warm.close()
            rss_start = rss_mb(pid)
            await asyncio.gather(*(drive(browser, url, i, log) for i in range(SESSIONS)))
            await browser.close()
            return log, rss_start

    with streamlit_server() as (url, proc):
        log, rss_start = asyncio.run(main(url, proc.pid))
        rss_end = rss_mb(proc.pid)
    by_session = {i: [x for x in log if x[0] == i] for i in range(SESSIONS)}
    assert all(len(v) >= 3 for v in by_session.values()), {i: len(v) for i, v in by_session.items()}
    # Every chart showed the core's numbers for that session's own setup and slider position.
    for i, entries in by_session.items():
        for _, front, top in entries[-3:]:
            assert top == pytest.approx(expected_max_kmh(i, front), rel=1e-9), (i, front)
    print(f"\n{len(log)} slider moves in {SOAK_SECONDS:.0f} s over {SESSIONS} sessions; server RSS "
          f"{rss_start:.0f} -> {rss_end:.0f} MB")
    assert rss_end < RSS_BOUND_MB
    assert rss_end - rss_start < GROWTH_BOUND_MB


def test_the_entry_point_freezes_startup_objects_once(monkeypatch):
    """Full collections over Streamlit's and Plotly's long-lived objects paused the server ~0.1 s per rerun."""
    import gc

    from tests.conftest import app

    at = app("app.py")
    assert gc.get_freeze_count() > 10_000
    again = []
    monkeypatch.setattr(gc, "freeze", lambda: again.append("freeze"))
    monkeypatch.setattr(gc, "collect", lambda *args: again.append("collect") or 0)
    at.run()
    assert again == []          # once per process, not on every rerun
