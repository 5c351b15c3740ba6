"""Per-browser-session state: setups A and B, the edit target, widgets bound to setup fields.

Setups live in ``st.session_state`` as validated, frozen :class:`Setup` objects,
one per browser session; a widget never holds the truth, it proposes a change
that is validated before it replaces the setup. A rejected change leaves the
setup as it was and shows its reason (:func:`show_flash`).
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import zlib
from typing import Any, Callable

import streamlit as st

from motodyn_core import Setup, ValidationError, ducati_848, setup_from_json, setup_to_json

WHICH = ("A", "B")
_FLASH = "_flash"
_KEPT = "_kept"


def _key(which: str) -> str:
    return f"setup_{which}"


def init() -> bool:
    """Create the session's setups once: from the URL if it carries valid ones, else the preset.

    True on the session's first run, when they were created.
    """
    if _key("A") in st.session_state:
        return False
    for which in WHICH:
        st.session_state[_key(which)] = ducati_848()
        st.session_state[f"rev_{which}"] = 0
    st.session_state["_sync"] = {}
    st.session_state[_KEPT] = {}
    for which in WHICH:
        code = st.query_params.get(which.lower())
        if not code:
            continue
        try:
            st.session_state[_key(which)] = decode_setup(code)
        except ValidationError as exc:
            flash(f"The link's setup {which} was not loaded: {exc}")
    return True


def get(which: str) -> Setup:
    """The current setup A or B."""
    init()
    return st.session_state[_key(which)]


def put(which: str, setup: Setup, *, from_widget: bool = False) -> None:
    """Replace setup A or B; widgets bound to it resync unless the change came from one."""
    st.session_state[_key(which)] = setup
    if not from_widget:
        st.session_state[f"rev_{which}"] += 1


def edit_target() -> str:
    """Which setup the page's sliders edit ("A" or "B")."""
    return st.session_state.get("edit_target", "A")


def compare() -> bool:
    """Whether charts overlay setup B on setup A."""
    return bool(st.session_state.get("compare", False))


def flash(message: str) -> None:
    """Queue an error message for the top of the page."""
    st.session_state.setdefault(_FLASH, []).append(message)


def show_flash() -> None:
    """Show and clear queued messages."""
    for msg in st.session_state.pop(_FLASH, []):
        st.error(msg)


# ---------------------------------------------------------------- setup fields

def field_value(setup: Setup, path: str) -> Any:
    """Value at ``"section.field"``."""
    sec, name = path.split(".")
    return getattr(getattr(setup, sec), name)


def with_field(setup: Setup, path: str, value: Any) -> Setup:
    """A copy of ``setup`` with one field changed; raises ValidationError if it is invalid."""
    sec, name = path.split(".")
    section = dataclasses.replace(getattr(setup, sec), **{name: value})
    return dataclasses.replace(setup, **{sec: section})


EDITED = " (edited)"


def edited_name(name: str) -> str:
    """The name of a setup changed by a slider: ``"... (edited)"``, once, within the 80-character limit."""
    if name.endswith(EDITED):
        return name
    return name[:80 - len(EDITED)] + EDITED


def _apply(which: str, path: str, wkey: str, to_si: Callable[[Any], Any], reruns: tuple[str, ...] = ()) -> None:
    old = get(which)
    try:
        new = with_field(old, path, to_si(st.session_state[wkey]))
    except ValidationError as exc:
        flash(f"Setup {which} unchanged: {exc}")
        st.session_state["_sync"].pop(wkey, None)   # the widget snaps back to the setup
        _rerun_app(reruns)
        return
    if new != old:
        # A slider edit makes a different machine: a file or chart named after the old one would lie.
        new = dataclasses.replace(new, name=edited_name(old.name))
    put(which, new, from_widget=True)
    if reruns and new.name == old.name:
        sync_query_params()   # app.py writes the address after a full run only
        rerun_only(reruns)
    _rerun_app(reruns)


def _rerun_app(reruns: tuple[str, ...]) -> None:
    # The rename and the refusal show outside the page's fragments; a widget inside a fragment
    # would otherwise rerun that fragment alone.
    if reruns:
        st.rerun()


def rerun_only(parts: tuple[str, ...]) -> None:
    """From a widget's callback: rerun only the page's fragments ``parts``.

    ``parts`` are keys of ``@st.fragment(key=...)`` on the page. What lies outside them (the
    header, the sidebar, the page's other sections) is left as it is, and so is its place in the
    browser: a full rerun re-renders, and marks stale, every element of the page and the sidebar,
    which on the gearing page took more browser time than the redrawn chart (python -m bench).
    """
    st.rerun(list(parts))


def reruns(*parts: str) -> dict:
    """``on_change`` and ``args`` for a widget whose move reruns only the fragments ``parts`` (:func:`rerun_only`)."""
    return dict(on_change=rerun_only, args=(parts,))


def sync_widget(wkey: str, which: str, value: Any) -> None:
    """Set a widget's value from setup ``which`` when the setup changed outside the widget."""
    sync = st.session_state.setdefault("_sync", {})
    rev = st.session_state[f"rev_{which}"]
    if wkey not in st.session_state or sync.get(wkey) != rev:
        st.session_state[wkey] = value
        sync[wkey] = rev


def bound(widget: Callable, label: str, path: str, *, key: str, to_ui: Callable = float,
          to_si: Callable = float, which: str | None = None, reruns: tuple[str, ...] = (), **kwargs) -> Any:
    """A widget bound to one field of the edited setup.

    ``to_ui`` converts the SI value to the widget's unit, ``to_si`` back. The
    widget's key is ``f"{key}.{which}"``. ``min_value`` and ``max_value`` are the range
    offered for a usual machine; a setup whose value lies outside it (a 1000 kg setup on
    a 150-400 kg slider, a sprocket from a loaded file) widens the range to its value, so
    the widget shows what the setup holds, never a clamped value, and never raises
    Streamlit's out-of-range error.

    ``reruns`` names the page's fragments that show what this field changes: an edit then reruns
    only them (:func:`rerun_only`). Without it, and for an edit that renames the setup (its first,
    "... (edited)", which the sidebar and file names show) or is refused (its message goes to the
    top of the page), the whole page reruns.
    """
    which = which or edit_target()
    wkey = f"{key}.{which}"
    value = to_ui(field_value(get(which), path))
    lo, hi = kwargs.get("min_value"), kwargs.get("max_value")
    if lo is not None and hi is not None and isinstance(value, (int, float)):
        value = type(lo)(value)
        kwargs["min_value"], kwargs["max_value"] = min(lo, value), max(hi, value)
    sync_widget(wkey, which, value)
    return widget(label, key=wkey, on_change=_apply, args=(which, path, wkey, to_si, tuple(reruns)), **kwargs)


def kept(key: str, default: Any) -> str:
    """A widget key whose value survives page switches (Streamlit drops unrendered widgets)."""
    store = st.session_state.setdefault(_KEPT, {})
    if key not in st.session_state:
        st.session_state[key] = store.get(key, default)
    store[key] = st.session_state[key]
    return key


def value(key: str, default: Any) -> Any:
    """The value of the kept widget ``key`` (see :func:`kept`), read before the widget is drawn.

    A widget's new value is in the session before the script reruns, so a page can draw
    its charts first and its controls after them (see :mod:`motodyn_ui.page`).
    """
    return st.session_state[kept(key, default)]


def value_in_range(key: str, default: int | float, lo: int | float, hi: int | float) -> int | float:
    """:func:`value` of a kept widget whose range follows the setup, brought inside ``[lo, hi]``.

    Call it before the widget is drawn with the same range: a start gear 3 kept from a
    six-gear setup becomes 2 when the setup has two gears, instead of Streamlit's
    out-of-range error (which would replace the page's controls by a traceback).
    """
    key = kept(key, default)
    clamped = type(lo)(min(max(st.session_state[key], lo), hi))
    if clamped != st.session_state[key]:
        st.session_state[key] = clamped
        st.session_state[_KEPT][key] = clamped
    return clamped


def remembered(key: str, default: Any) -> Any:
    """The kept value of a widget that is not drawn in this run (see :func:`kept`).

    It is written back to the session, so that the widget starts from it when drawn
    again: otherwise Streamlit would bring back the value first given to the key.
    """
    store = st.session_state.setdefault(_KEPT, {})
    value = store.setdefault(key, default)
    st.session_state[key] = value
    return value


# ---------------------------------------------------------------- links

def encode_setup(setup: Setup) -> str:
    """Compact URL-safe text of a setup (zlib + base64 of its JSON)."""
    raw = setup_to_json(setup, indent=None).encode()
    return base64.urlsafe_b64encode(zlib.compress(raw, 9)).decode().rstrip("=")


def decode_setup(code: str) -> Setup:
    """Inverse of :func:`encode_setup`; raises ValidationError for anything else."""
    if not isinstance(code, str) or len(code) > 20_000:
        raise ValidationError("the setup in the link is too long")
    d = zlib.decompressobj()
    try:
        text = d.decompress(base64.urlsafe_b64decode(code + "=" * (-len(code) % 4)), 64 * 1024)
    except (binascii.Error, ValueError, zlib.error):
        raise ValidationError("the setup in the link is damaged") from None
    if d.unconsumed_tail:
        raise ValidationError("the setup in the link is too large")
    return setup_from_json(text)


def sync_query_params() -> None:
    """Write both setups into the URL so that a link reproduces the view.

    Both in one ``update`` (one message to the browser), and only when they changed: Streamlit's
    browser side records every query-string message as a new history entry (see
    :func:`replace_history`).
    """
    codes = {which.lower(): encode_setup(get(which)) for which in WHICH}
    if any(st.query_params.get(k) != code for k, code in codes.items()):
        st.query_params.update(codes)


# Streamlit (1.68) has no public way to rewrite the address without a new history entry: its
# browser side calls history.pushState for every query-string change. Page switches clear the
# query string, so each page cost three entries (page, then a, then b) and Back three presses.
# This script makes a pushState that keeps the path a replaceState: a page switch still adds
# one entry, a setup change in the address adds none. tests/test_browser_setup.py
# (test_back_takes_one_press_per_page) fails if a Streamlit upgrade changes either side.
_REPLACE_SAME_PAGE_HISTORY = """<script>
if (!window.__motodynHistory) {
  window.__motodynHistory = true;
  const push = window.history.pushState.bind(window.history);
  window.history.pushState = function (data, unused, url) {
    const next = new URL(url, window.location.href);
    if (next.pathname === window.location.pathname) {
      return window.history.replaceState(data, unused, url);
    }
    return push(data, unused, url);
  };
}
</script>"""


def replace_history() -> None:
    """Install, in the browser, the rule that a setup change in the address adds no history entry.

    Call once per session (a new browser page is a new session); the rule stays in the page.
    """
    st.html(_REPLACE_SAME_PAGE_HISTORY, unsafe_allow_javascript=True)
