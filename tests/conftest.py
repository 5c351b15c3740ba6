"""Shared test helpers: AppTest runs, Plotly JSON decoding, download capture."""

from __future__ import annotations

import base64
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


def no_exception(at) -> None:
    assert not at.exception, [e.value for e in at.exception]
