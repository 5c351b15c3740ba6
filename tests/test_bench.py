"""A smoke of ``python -m bench``: its settle-time measurement runs on every slider of a page.

Its own module: it starts its own Playwright, which must not overlap test_browser.py's.
"""


def test_settle_benchmark_measures_every_slider_of_a_page():
    """One press a slider on one page; the figures themselves are the bench's to report, not a test's."""
    from playwright.sync_api import sync_playwright

    from bench import latency

    with sync_playwright() as p:
        base, sliders = latency.settle_latencies(p, presses=1, pages=[("gearing", 1)])
    labels = [label for page, label in sliders]
    assert "Front sprocket (A)" in labels and "Rear sprocket (A)" in labels and len(labels) >= 3
    assert 0 < base < 10 and all(0 < t < 30 for t in sliders.values())
