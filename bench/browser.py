"""A real Streamlit server and Debian's headless Chromium: the plumbing shared by the benchmarks and the
browser tests (tests/browser.py builds on it; the benchmarks import nothing from tests)."""

from __future__ import annotations

import contextlib
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time
import urllib.request

ROOT = pathlib.Path(__file__).resolve().parent.parent
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = ROOT / "artifacts" / "screenshots"

# Resolves once the main area has had no DOM change for `quiet` ms and the script is idle.
QUIET_JS = """([quiet, timeout]) => new Promise((resolve, reject) => {
  const root = document.querySelector('[data-testid="stMain"]') || document.body;
  let last = performance.now();
  const obs = new MutationObserver(() => { last = performance.now(); });
  obs.observe(root, {subtree: true, childList: true, attributes: true, characterData: true});
  const start = performance.now();
  const tick = () => {
    const running = document.querySelector('[data-testid="stStatusWidget"]');
    const stale = document.querySelector('[data-stale="true"]');
    const now = performance.now();
    if (!running && !stale && now - last >= quiet) { obs.disconnect(); resolve(now - start); }
    else if (now - start > timeout) { obs.disconnect(); reject(new Error('page never settled')); }
    else setTimeout(tick, 20);
  };
  tick();
})"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def streamlit_server(script: str = "app.py", port: int | None = None):
    """Run ``streamlit run script`` on 127.0.0.1 in its own process group; yield its URL."""
    port = port or free_port()
    cmd = [sys.executable, "-m", "streamlit", "run", script, "--server.headless", "true",
           "--server.address", "127.0.0.1", "--server.port", str(port),
           "--browser.gatherUsageStats", "false", "--server.fileWatcherType", "none"]
    log = open(ROOT / "artifacts" / f"streamlit-{port}.log", "w") if (ROOT / "artifacts").exists() \
        else subprocess.DEVNULL
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"{url}/_stcore/health", timeout=2) as r:
                    if r.read().strip() == b"ok":
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"streamlit did not start (exit {proc.poll()})")
            time.sleep(0.2)
        yield url, proc
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)


def require_chromium() -> str:
    """Debian's Chromium, or a loud failure saying how to install it (never a skip)."""
    if not os.access(CHROMIUM, os.X_OK):
        raise RuntimeError(f"{CHROMIUM} is missing: run scripts/test.sh (it installs Debian's chromium) "
                           "or apt-get install chromium")
    return CHROMIUM


def launch(playwright):
    return playwright.chromium.launch(executable_path=require_chromium(), args=ARGS, headless=True)


def settle(page, quiet_ms: int = 400, timeout_ms: int = 60000) -> float:
    """Wait until the page has finished rendering; returns the time waited [ms]."""
    return page.evaluate(QUIET_JS, [quiet_ms, timeout_ms])
