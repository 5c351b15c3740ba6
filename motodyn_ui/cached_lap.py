"""Cached lap-time calls, shared by all sessions (their CSV columns are motodyn_core.tables').

Cached only where measured slow on this project's 2-core machine (idle to heavily loaded): one
lap (15-150 ms), the g-g envelope at three speeds (5-30 ms) and the sprocket grid scored by lap
time (0.3-2.6 s); a slider moved back and forth then finds both of its laps cached. A braking
run (about 5 ms) and a shipped circuit (``tracks.load_track`` keeps its own cache) are not
cached here. Setups and options are
frozen dataclasses hashed by their ``repr``; a track by its name, line, spacing and the bytes
of its curvature (its ``repr`` shortens long arrays, so it cannot tell two tracks apart).
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np
import streamlit as st

from motodyn_core import Setup
from motodyn_core.envelope import EnvelopeOptions, gg_envelope
from motodyn_core.laptime import Lap, LapOptions, lap, lap_times_for_sprockets
from motodyn_core.tracks import Track, track_from_csv


def _track_key(track: Track) -> tuple:
    return (track.name, track.line, track.step, track.length, track.smoothing,
            hashlib.blake2b(track.curvature.tobytes(), digest_size=16).hexdigest())


_HASH = {Setup: repr, LapOptions: repr, EnvelopeOptions: repr, Track: _track_key}
_CACHE = dict(max_entries=64, ttl=1800, show_spinner=False, hash_funcs=_HASH)


@st.cache_data(**_CACHE)
def _lap(setup: Setup, track: Track, options: LapOptions) -> Lap:
    return lap(setup, track, options)


def lap_of(setup: Setup, track: Track, options: LapOptions) -> Lap:
    """One closed lap (:func:`motodyn_core.laptime.lap`, three equal sectors), cached.

    The name scores nothing: A and B equal but for their names, or a setup renamed "(edited)" by a
    slider, find the same lap, which then carries the setup's own name.
    """
    res = _lap(dataclasses.replace(setup, name="lap"), track, options)
    return dataclasses.replace(res, setup_name=setup.name)


@st.cache_data(**_CACHE)
def envelope(setup: Setup, speeds: tuple, options: EnvelopeOptions):
    """The g-g boundary at each speed of ``speeds`` [m/s] (:func:`motodyn_core.envelope.gg_envelope`)."""
    return gg_envelope(setup, np.asarray(speeds, dtype=float), n=121, options=options)


@st.cache_data(max_entries=16, ttl=1800, show_spinner=False)
def uploaded_track(data: bytes, name: str) -> Track:
    """A user's track CSV (:func:`motodyn_core.tracks.track_from_csv`, 1 m stations)."""
    return track_from_csv(data, name=name)


@st.cache_data(max_entries=16, ttl=1800, show_spinner=False, hash_funcs=_HASH)
def sprocket_grid_lap_time(setup: Setup, track: Track, fronts: tuple, rears: tuple,
                           options: LapOptions | None = None) -> dict:
    """The front x rear sprocket grid scored by lap time on one track, in one batched solve.

    Returns
    -------
    dict
        ``front``, ``rear``: tooth counts, shape (nf, nr); ``lap_time``: lap time [s], shape
        (nf, nr) (:func:`motodyn_core.laptime.lap_times_for_sprockets`).
    """
    f, r = np.asarray(fronts, dtype=int), np.asarray(rears, dtype=int)
    times = lap_times_for_sprockets(setup, track, f, r, options)
    front, rear = np.meshgrid(f, r, indexing="ij")
    return {"front": front, "rear": rear, "lap_time": times}
