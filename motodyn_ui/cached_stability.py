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
LOCUS_POINTS = 150
#: The summary's range: 0-300 km/h, from 0.5 m/s for the motorcycle (its tyre lag divides by
#: the speed). [m/s]
SUMMARY_MIN_MOTORCYCLE, SUMMARY_MAX = 0.5, 300.0 * KMH
#: Speeds of the summary's grid (2 km/h apart for the motorcycle).
SUMMARY_POINTS = 200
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


#: The critical speeds the table shows: (mode, what it becomes above that speed).
CRITICAL = (("weave", "stable"), ("capsize", "unstable"), ("wobble", "unstable"))


def _first_crossing(track, becomes: str, part=slice(None)):
    """(index i of the first interval [i, i+1] where the mode becomes ``becomes``, real parts) or None."""
    re, present = track.real[part], track.present[part]
    a, b = re[:-1], re[1:]
    hit = present[:-1] & present[1:] & ((a > 0) & (b <= 0) if becomes == "stable" else (a < 0) & (b >= 0))
    i = np.flatnonzero(hit)
    return None if i.size == 0 else (int(i[0]), re)


def _crossings(setup, grid, *, rounds: int = 3, points: int = 16) -> dict:
    """{mode: lowest speed in the grid's range where it becomes stable or unstable (CRITICAL), or None}.

    The same crossings as :func:`motodyn_core.stability.critical_speed` (the labelled mode's real
    part through zero, real-pair parents counted), found by bracketing on the grid, then ``rounds``
    subdivisions of every bracket into ``points`` speeds, all modes' brackets in one stacked
    eigenproblem per round (a scalar root finder makes a dozen single-speed calls per mode), and a
    final linear interpolation: the bracket shrinks by (points - 1)^rounds, from 0.42 m/s to
    1.2e-4 m/s, and the interpolation's error is of the order of its square. [m/s]
    """
    names = [r.name for r in grid.rules.rules]
    out, brackets = {}, {}
    for name, becomes in CRITICAL:
        hit = _first_crossing(grid.mode(name, real_pair=True), becomes) if name in names else None
        out[name] = None
        if hit is not None:
            i, re = hit
            brackets[name] = (grid.speeds[i], grid.speeds[i + 1], re[i], re[i + 1])
    for _ in range(rounds):
        if not brackets:
            break
        todo = list(brackets)
        sub = _modes(setup, np.concatenate([np.linspace(brackets[n][0], brackets[n][1], points) for n in todo]))
        for k, name in enumerate(todo):
            part = slice(k * points, (k + 1) * points)
            hit = _first_crossing(sub.mode(name, real_pair=True), dict(CRITICAL)[name], part)
            if hit is not None:           # else the label changed inside the bracket: keep the bracket
                j, re = hit
                v = sub.speeds[part]
                brackets[name] = (v[j], v[j + 1], re[j], re[j + 1])
    for name, (lo, hi, re_lo, re_hi) in brackets.items():
        out[name] = float(lo + (hi - lo) * re_lo / (re_lo - re_hi)) if re_lo != re_hi else float(lo)
    return out


@st.cache_data(**_CACHE)
def summary(setup: Setup | None) -> dict:
    """:func:`motodyn_core.tables.stability_record` over 0-300 km/h.

    The bicycle's critical speeds are :func:`motodyn_core.whipple.critical_speeds` (exact
    characteristic-polynomial roots); the motorcycle's are :func:`_crossings` on the summary's
    grid, which costs a tenth of :func:`motodyn_core.sharp.critical_speeds` (Brent's method on
    single-speed eigenproblems) and agrees with it to 1e-6 m/s (tests/test_page_stability.py).
    """
    if setup is None:
        modes = _modes(setup, np.linspace(0.0, SUMMARY_MAX, 2 * SUMMARY_POINTS))
        c = whipple.critical_speeds(params(setup), SUMMARY_MAX, grid=500)
        crit = {"weave": c.weave, "capsize": c.capsize, "wobble": None}
    else:
        modes = _modes(setup, np.linspace(SUMMARY_MIN_MOTORCYCLE, SUMMARY_MAX, SUMMARY_POINTS))
        crit = _crossings(setup, modes)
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
