"""Shared test helpers: AppTest runs, Plotly JSON decoding, download capture."""

from __future__ import annotations

import base64
import contextlib
import io
import json
import pathlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOWNLOADS: dict[str, object] = {}


@pytest.fixture(autouse=True, scope="session")
def _capture_downloads():
    """Keep every file (or deferred file maker) Streamlit registers, so tests can read downloads."""
    from streamlit.runtime.media_file_manager import MediaFileManager
    from streamlit.runtime.memory_media_file_storage import MemoryMediaFileStorage

    original = MemoryMediaFileStorage.load_and_get_id
    original_deferred = MediaFileManager.add_deferred

    def load_and_get_id(self, path_or_data, mimetype, kind, filename=None):
        file_id = original(self, path_or_data, mimetype, kind, filename)
        if isinstance(path_or_data, (bytes, bytearray)):
            DOWNLOADS[file_id] = bytes(path_or_data)
        return file_id

    def add_deferred(self, data_callable, *args, **kwargs):
        file_id = original_deferred(self, data_callable, *args, **kwargs)
        DOWNLOADS[file_id] = data_callable
        return file_id

    MemoryMediaFileStorage.load_and_get_id = load_and_get_id
    MediaFileManager.add_deferred = add_deferred
    yield
    MemoryMediaFileStorage.load_and_get_id = original
    MediaFileManager.add_deferred = original_deferred


def pytest_collection_modifyitems(items):
    """Mark every test of the real-browser modules ``browser`` (select with -m browser / -m "not browser")."""
    for item in items:
        name = item.path.name
        if name.startswith("test_browser") or name == "test_bench.py":
            item.add_marker(pytest.mark.browser)


@pytest.fixture(scope="module")
def browser():
    """A Streamlit server of the app and Debian's headless Chromium, one pair per test module: (url, browser)."""
    from playwright.sync_api import sync_playwright

    from tests.browser import ARTIFACTS, launch, streamlit_server

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with streamlit_server() as (url, _), sync_playwright() as p:
        b = launch(p)
        yield url, b
        b.close()


def html_tables(at) -> list:
    """The static tables a page drew with ``motodyn_ui.page.table``, as DataFrames of their shown text."""
    import html.parser

    import pandas as pd

    class Cells(html.parser.HTMLParser):
        def __init__(self):
            super().__init__()
            self.rows, self.cell = [], None

        def handle_starttag(self, tag, attrs):
            if tag == "tr":
                self.rows.append([])
            elif tag in ("td", "th"):
                self.cell = ""

        def handle_data(self, data):
            if self.cell is not None:
                self.cell += data

        def handle_endtag(self, tag):
            if tag in ("td", "th") and self.cell is not None:
                self.rows[-1].append(self.cell.strip())
                self.cell = None

    out = []
    for el in at.get("html"):
        body = el.proto.body
        if "motodyn-table" not in body:
            continue
        p = Cells()
        p.feed(body)
        rows = [r for r in p.rows if r]
        head = rows[0]
        data = [r for r in rows[1:] if len(r) == len(head)]
        out.append(pd.DataFrame([r[1:] for r in data], index=[r[0] for r in data], columns=head[1:]))
    return out


def app(page: str = "app.py"):
    """An AppTest of a page file (or the entry point), run once."""
    from streamlit.testing.v1 import AppTest

    at = AppTest.from_file(str(ROOT / page), default_timeout=60)
    return at.run()


def cli_out(*argv) -> str:
    """What ``python -m motodyn_core *argv`` prints, asserting that it exits 0."""
    from motodyn_core import cli

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert cli.main(list(argv)) == 0
    return out.getvalue()


def download(at, key: str) -> str:
    """Text of the download button with ``key``."""
    btn = [b for b in at.get("download_button") if b.proto.id.endswith(key)]
    assert btn, f"no download button {key}"
    proto = btn[0].proto
    if proto.HasField("deferred_file_id"):
        data = DOWNLOADS[proto.deferred_file_id]()   # what a click would produce
        return data.decode() if isinstance(data, bytes) else data
    file_id = proto.url.rsplit("/", 1)[1].split(".")[0]
    return DOWNLOADS[file_id].decode()


def _decode(v):
    if isinstance(v, dict) and "bdata" in v and "dtype" in v:
        arr = np.frombuffer(base64.b64decode(v["bdata"]), dtype=v["dtype"])
        return arr.reshape(v["shape"]) if "shape" in v and isinstance(v["shape"], list) else arr
    if isinstance(v, dict):
        return {k: _decode(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_decode(x) for x in v]
    return v


def chart(at, key: str) -> dict:
    """The figure a page sent to the browser under ``key`` (see motodyn_ui.plot), arrays decoded."""
    els = [el for el in at.get("bidi_component") if el.proto.component_name == "motodyn.plotly"
           and el.proto.id.endswith(key)]
    assert els, f"no chart {key}"
    return _decode(json.loads(json.loads(els[0].proto.json)))


def trace(fig: dict, name_part: str, n: int = 0) -> dict:
    tr = [t for t in fig["data"] if name_part in str(t.get("name", ""))]
    assert len(tr) > n, f"no trace named like {name_part!r}: {[t.get('name') for t in fig['data']]}"
    return tr[n]


def move(at, kind: str, key: str, value):
    """Set the widget ``key`` (an AppTest accessor such as "slider") to ``value`` and run, as a user would.

    Pages rerun only the fragments that a control changes (motodyn_ui.state.rerun_only). AppTest
    (Streamlit 1.68) then keeps only those fragments' elements in its tree, where the browser keeps
    the rest of the page as it was (tests/test_browser.py::test_a_control_reruns_only_what_it_changes).
    So the page the user sees is rebuilt here, the run's elements over the page before it, and must
    equal a full rerun's: a fragment that should have rerun and did not fails by its stale chart or
    text. The full rerun's tree is returned, for the test to go on with.
    """
    before_charts, before_texts = _drawn(at)
    getattr(at, kind)(key=key).set_value(value)
    at.run()
    no_exception(at)
    drawn_charts, drawn_texts = _drawn(at)
    at.run()
    no_exception(at)
    charts, texts = _drawn(at)
    seen = {**before_charts, **drawn_charts}
    stale = [k for k, fig in charts.items() if seen.get(k) != fig]
    assert not stale, f"after moving {key}, these charts differ from a full run's: {stale}"
    stale = [t for t in texts if t not in drawn_texts and t not in before_texts]
    assert not stale, f"after moving {key}, the page lacks texts a full run shows: {stale[:3]}"
    return at


def _drawn(at):
    """The charts (by element id) and texts of an AppTest tree."""
    charts = {el.proto.id: el.proto.json for el in at.get("bidi_component")}
    texts = [el.proto.body for el in at.get("html")] + [m.value for m in at.markdown] + \
        [m.value for m in at.caption] + [m.value for m in at.subheader] + [m.value for m in at.warning]
    return charts, texts


def no_exception(at) -> None:
    assert not at.exception, [e.value for e in at.exception]
