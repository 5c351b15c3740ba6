"""Cached calls into the stability models (issue 12), shared by all sessions.

``setup`` is a :class:`~motodyn_core.Setup` (the motorcycle of Sharp 1971 built from it,
:func:`motodyn_core.sharp.from_setup`) or None for the Whipple-Carvallo benchmark bicycle
(:data:`motodyn_core.whipple.BENCHMARK`), which has no setup. Speeds are SI [m/s] here.
"""

from __future__ import annotations

import numpy as np
import streamlit as st

from motodyn_core import Setup, sharp, whipple
from motodyn_core import stability as stab
from motodyn_core.tables import KMH, stability_record

_CACHE = dict(max_entries=128, ttl=1800, show_spinner=False, hash_funcs={Setup: repr})
#: Speeds of the plotted root locus.
LOCUS_POINTS = 200
#: The summary's range: 0-300 km/h, from 0.5 m/s for the motorcycle (its tyre lag divides by
#: the speed). [m/s]
SUMMARY_MIN_MOTORCYCLE, SUMMARY_MAX = 0.5, 300.0 * KMH
#: Named modes of each machine, in display order.
MODES = {"motorcycle": ("weave", "wobble", "capsize"), "bicycle": ("weave", "capsize", "castering")}
#: Coordinate each mode's shape is given per unit of: the one a rider feels the mode in.
REFERENCE = {"weave": "roll", "capsize": "roll", "wobble": "steer", "castering": "steer"}


def kind(setup: Setup | None) -> str:
    """"motorcycle" or "bicycle"."""
    return "bicycle" if setup is None else "motorcycle"


def params(setup: Setup | None):
    """The model's parameters: SharpParameters of the setup, or the benchmark bicycle."""
    return whipple.BENCHMARK if setup is None else sharp.from_setup(setup)


def _modes(setup, speeds):
    return (whipple if setup is None else sharp).modes(params(setup), speeds)


def wheelbase(setup: Setup | None) -> float:
    """[m]"""
    return whipple.BENCHMARK.w if setup is None else setup.vehicle.wheelbase


@st.cache_data(**_CACHE)
def locus(setup: Setup | None, speed_min: float, speed_max: float) -> stab.Modes:
    """Labelled modes at LOCUS_POINTS speeds from speed_min to speed_max [m/s]."""
    return _modes(setup, np.linspace(speed_min, speed_max, LOCUS_POINTS))


@st.cache_data(**_CACHE)
def summary(setup: Setup | None) -> dict:
    """:func:`motodyn_core.tables.stability_record` over 0-300 km/h (critical speeds by root finding)."""
    p = params(setup)
    if setup is None:
        modes = _modes(setup, np.linspace(0.0, SUMMARY_MAX, 400))
        c = whipple.critical_speeds(p, SUMMARY_MAX, grid=500)
        crit = {"weave": c.weave, "capsize": c.capsize, "wobble": None}
    else:
        modes = _modes(setup, np.linspace(SUMMARY_MIN_MOTORCYCLE, SUMMARY_MAX, 300))
        c = sharp.critical_speeds(p, SUMMARY_MIN_MOTORCYCLE, SUMMARY_MAX, grid=60)
        crit = {"weave": c.weave, "capsize": c.capsize, "wobble": c.wobble}
    return stability_record(modes, crit)


@st.cache_data(**_CACHE)
def shapes(setup: Setup | None, speed: float) -> dict:
    """{mode name: ModeShape at the one speed [m/s]} for the machine's named modes.

    Per unit of :data:`REFERENCE`'s coordinate; a weave below its birth speed is its larger real
    parent root (``real_pair``).
    """
    p = params(setup)
    modes = _modes(setup, [speed])
    out = {}
    for name in MODES[kind(setup)]:
        if setup is None:
            out[name] = whipple.mode_shape(p, modes, name, reference=REFERENCE[name], real_pair=True)
        else:
            out[name] = stab.mode_shape(modes, name, reference=REFERENCE[name], real_pair=True)
    return out


@st.cache_data(**_CACHE)
def response(setup: Setup | None, speed: float, torque: float, duration: float, end: float = 5.0,
             step_s: float = 0.01):
    """Response to a steering-torque pulse of ``torque`` [N m] for ``duration`` [s] from t = 0."""
    t = stab.time_grid(end, step_s)
    u = stab.pulse(t, torque, duration)
    return (whipple if setup is None else sharp).steer_torque_response(params(setup), speed, u, t)
