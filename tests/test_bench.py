"""A smoke of ``python -m bench`` (issue 7): its page-latency measurement runs on every page.

Its own module: it starts its own Playwright, which must not overlap test_browser.py's.
"""


def test_latency_benchmark_runs_on_every_page():
    """Two presses a page; the figures themselves are the bench's to report, not a test's."""
    from playwright.sync_api import sync_playwright

    from bench import latency

    with sync_playwright() as p:
        base, pages = latency.page_latencies(p, presses=2)
    assert set(pages) == {path for path, _, _ in latency.PAGES}
    assert 0 < base < 10 and all(0 < t < 30 for t in pages.values())
