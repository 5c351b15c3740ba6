"""Pieces every page uses: the header, metric tables, CSV downloads.

Partial reruns: on the acceleration, gearing, cornering, stability and lap time pages, the outputs live
in keyed fragments (``@st.fragment(key=...)``) and the controls outside them; each control's callback reruns
only the fragments that show what it changes (:func:`motodyn_ui.state.rerun_only`). A full
rerun re-renders, and marks stale, every element of the page and the sidebar; a partial one
touches only the redrawn section, and the control being moved is not re-rendered at all.
A setup's first edit (its rename to "... (edited)", shown in the sidebar and file names)
and a refused edit still rerun the whole page. tests.conftest.move checks, control by
control, that the page after a partial rerun is the page of a full run.

Charts first: Streamlit sends each element to the browser when the script reaches it, and
the browser redraws elements in that order. Within a page or fragment, a chart is drawn before the
notes and tables above or beside it (into containers laid out first), its inputs read from
the session (:func:`motodyn_ui.state.value`: a moved widget's value is there before the rerun).
"""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import streamlit as st

from motodyn_core.tables import to_csv

from . import plot, state


def _through_entry_point() -> None:
    """Rerun through app.py when Streamlit served this page file on its own.

    Until some session has run app.py's ``st.navigation`` in this server process, Streamlit
    (1.68) serves a URL such as ``/gearing`` the old multipage way, from the ``pages/`` folder,
    without the entry point: no sidebar, no wide layout. ``st.navigation`` clears that
    process-wide flag; clearing it here and rerunning lets the same URL reach app.py.

    ``PagesManager.uses_pages_directory`` is private Streamlit API, kept here and nowhere else:
    the public way out (a page folder not named ``pages/``, which Streamlit never serves on its
    own) would move every page file. tests/test_ui_state.py checks that the attribute exists and
    that a ``pages/`` folder sets it and ``st.navigation`` clears it, so an upgrade that changes
    it fails there; tests/test_browser.py checks a deep link to a fresh server end to end.
    """
    from streamlit.runtime.pages_manager import PagesManager

    if PagesManager.uses_pages_directory:
        PagesManager.uses_pages_directory = False
        st.rerun()


def header(title: str, caption: str = "") -> None:
    """Page title, session state, and any queued error."""
    _through_entry_point()
    state.init()
    st.title(title)
    if caption:
        st.caption(caption)
    state.show_flash()


def slug(text: str) -> str:
    """File-name-safe form of a setup name."""
    return re.sub(r"[^A-Za-z0-9]+", "-", text).strip("-").lower() or "setup"


def csv_download(label: str, columns, *, what: str, variant: str, setup_name: str, key: str,
                 which: str | None = None) -> None:
    """A download button for columns as CSV, named after what, variant and setup.

    ``which`` ("A" or "B") goes into the file name, so that A's and B's files never share a
    name when the setups do; without it, a ``key`` ending in ``_A`` or ``_B`` (every page's
    per-setup buttons) gives it. ``columns`` is a dict of columns or a function returning
    one. The CSV is made when the button is clicked: formatting thousands of rows on every rerun, and
    re-rendering a button whose file changed, cost more than the physics.
    """
    def make() -> str:
        return to_csv(columns() if callable(columns) else columns)

    if which is None and key[-2:] in ("_A", "_B"):
        which = key[-1]
    part = f"{which}_" if which else ""
    st.download_button(label, data=make, file_name=f"motodyn_{what}_{variant}_{part}{slug(setup_name)}.csv",
                       mime="text/csv", key=key, on_click="ignore")


def compare_table(records: dict, labels: dict | None = None) -> pd.DataFrame:
    """Rows of figures for A (and B, and B - A) as text.

    None shows as "not reached"; B - A is blank where it has no meaning (texts, yes/no, or a
    figure one of the runs did not reach).
    """
    keys = list(next(iter(records.values())))
    data = {name: [_fmt(rec[k]) for k in keys] for name, rec in records.items()}
    if len(records) == 2:
        a, b = records.values()
        data["B - A"] = [_fmt(b[k] - a[k]) if _number(a[k]) and _number(b[k]) else "" for k in keys]
    return pd.DataFrame(data, index=[(labels or {}).get(k, k) for k in keys])


def _number(x) -> bool:
    return isinstance(x, (int, float, np.number)) and not isinstance(x, (bool, np.bool_))


def table(data, *, fmt: str | None = None, hide_index: bool = False, labels: dict | None = None) -> None:
    """A static HTML table: float columns shown with printf ``fmt``, yes/no for booleans, text as is.

    ``labels`` renames column headers on screen only (the data, and its CSV, keep their names);
    with ``hide_index`` the first column becomes the row labels. One ``st.html`` element, not
    ``st.dataframe`` or ``st.table``: after a slider move on the gearing page the data grid's cells
    were the last thing on the page to change, about 250 ms after the chart (``st.table`` renders
    each cell as Markdown, not much cheaper); a plain table is one DOM update (python -m bench).
    """
    df = data if isinstance(data, pd.DataFrame) else pd.DataFrame(data)
    labels = labels or {}
    shown = pd.DataFrame({labels.get(c, c): [fmt % x if fmt and df[c].dtype.kind == "f" else _fmt(x)
                                             for x in df[c]] for c in df.columns}, index=df.index)
    if hide_index:
        shown = shown.set_index(shown.columns[0])
    st.html(_TABLE_CSS + f'<div class="motodyn-table">{shown.to_html(border=0, index_names=False)}</div>')


_TABLE_CSS = ("<style>.motodyn-table table{border-collapse:collapse;font-size:0.9rem;margin-bottom:0.5rem}"
              ".motodyn-table th,.motodyn-table td{padding:0.2rem 0.6rem;text-align:right;white-space:nowrap;"
              "border-bottom:1px solid rgba(49,51,63,0.15)}.motodyn-table thead th{font-weight:600}"
              ".motodyn-table{overflow-x:auto}</style>")


def _fmt(x, fmt: str = "{:.2f}") -> str:
    if x is None:
        return "not reached"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (float, np.floating)):
        if not np.isfinite(x):
            return ""                                        # never "nan" on screen
        text = fmt.format(x)
        return text[1:] if text.startswith("-") and float(text) == 0 else text   # no "-0.00"
    return str(x).replace("_", " ")


def setups_in_view() -> dict:
    """{"A": setup} or {"A": setup, "B": setup} when comparing."""
    out = {"A": state.get("A")}
    if state.compare():
        out["B"] = state.get("B")
    return out


def compute_or_last(key: str, compute, what: str):
    """``compute()``, remembered under ``key``; on a ValidationError show why and return the last good result.

    The page then keeps showing what it showed before the bad input, never a traceback. With no
    good result yet (a bad setup in a new session) the result is None: the page still draws the
    controls that fix the input (``... or st.stop()`` where there are none to draw).
    """
    from motodyn_core import ValidationError

    store = st.session_state.setdefault("_last_good", {})
    try:
        result = compute()
    except ValidationError as exc:
        if key in store:
            st.error(f"{what}: {exc}. Showing the last valid result.")
            return store[key]
        st.error(f"{what}: {exc}")
        return None
    store[key] = result
    return result


def chart(fig, *, key: str, where=None) -> None:
    """Draw a figure as built, updated in place on later reruns (see :mod:`motodyn_ui.plot`)."""
    if where is None:
        plot.chart(fig, key=key)
    else:
        with where:
            plot.chart(fig, key=key)
