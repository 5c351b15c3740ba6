"""Cached calls into the core, shared by all sessions (st.cache_data returns copies).

Arguments are frozen dataclasses, so equal setups hit the same entry; they are
hashed by their ``repr`` (exact for the floats, ints and strings they hold), twenty
times faster than Streamlit's walk over their fields. So are the tuples of numbers
(angles, teeth): Streamlit hashed the cornering page's 120 steering angles one by one,
3 ms per call. Every cache is bounded in
entries and age so that many users cannot grow memory.
"""

from __future__ import annotations

import numpy as np
import streamlit as st

from motodyn_core import Setup
from motodyn_core.gearing import gearing_table, sprocket_grid, thrust_curves
from motodyn_core.rectilinear import AccelerationOptions, compute_metrics, simulate
from motodyn_core.turning import turn

_HASH = {Setup: repr, AccelerationOptions: repr, tuple: repr}
_CACHE = dict(max_entries=128, ttl=1800, show_spinner=False, hash_funcs=_HASH)


@st.cache_data(**_CACHE)
def acceleration(setup: Setup, variant: str, gear: int, options: AccelerationOptions):
    """One run and its metrics."""
    run = simulate(setup, variant, gear=gear, options=options)
    return run, compute_metrics(run)


@st.cache_data(**_CACHE)
def turning(setup: Setup, variant: str, roll: tuple, steer: tuple):
    """Steady turns on the grid roll x steer (tuples of radians, for hashing)."""
    return turn(setup, np.asarray(roll)[:, None], np.asarray(steer)[None, :], variant)


@st.cache_data(**_CACHE)
def gearing(setup: Setup, options: AccelerationOptions):
    """Per-gear table and thrust curves."""
    speeds = np.linspace(1.0, 90.0, 200)
    return gearing_table(setup, options), thrust_curves(setup, speeds, options)


@st.cache_data(max_entries=32, ttl=1800, show_spinner="Scoring sprocket pairs...", hash_funcs=_HASH)
def grid(setup: Setup, fronts: tuple, rears: tuple, options: AccelerationOptions):
    """Front x rear sprocket grid scored by full corrected runs."""
    return sprocket_grid(setup, np.asarray(fronts), np.asarray(rears), options)
