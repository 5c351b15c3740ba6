"""Race circuits as closed lines: arc length, heading, curvature (issue 13).

A track is a closed curve in the ground plane. Its points (the shipped TUMFTM
centre and race lines, or a user's CSV) are joined by a periodic cubic spline
through the points, parameterised by chord length; the spline is resampled at a
uniform arc-length step; the curvature is the spline's analytic curvature
smoothed by a periodic Gaussian of standard deviation ``smoothing`` [m] along
the arc. Everything is periodic, so the start line has no end effects.

Conventions: x, y [m] in the source's right-handed planar frame; heading psi
anticlockwise from +x [rad];
curvature kappa = d psi / d s [1/m], positive for a left-hand turn (the centre
of the turn on the left of the direction of travel). The lines run in the race
direction; s = 0 at the first point of the file (on the main straight for the
shipped circuits; the source does not mark the timing line).
docs/model/tracks.md gives the data source, the smoothing, the validation rules
and the corner counts.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

import numpy as np
from scipy.interpolate import CubicSpline

from ._results import array_equality
from .errors import ValidationError

__all__ = ["Track", "TrackInfo", "Corners", "TRACKS", "CREDIT", "DEFAULT_SMOOTHING",
           "list_tracks", "load_track", "track_from_csv", "track_from_xy", "find_corners",
           "sector_bounds"]

#: Folder of the shipped circuits, found from this file so that a clean clone works
#: from any working directory.
DATA_DIR = Path(__file__).resolve().parent / "data" / "tracks"

#: Attribution that must accompany the shipped lines wherever they are shown.
CREDIT = ("Circuits: TUMFTM racetrack-database (Technical University of Munich, Chair of "
          "Automotive Technology), LGPL-3.0; centre lines from OpenStreetMap "
          "\u00a9 OpenStreetMap contributors, ODbL.")

#: Default standard deviation of the Gaussian that smooths the curvature. [m]
#: The sources are sampled every 5 m, so wavelengths below 10 m are not resolved;
#: a 5 m Gaussian passes < 1 % of a 10 m wavelength and > 95 % of 100 m, and it
#: keeps 99.7 % of the apex curvature of any constant-radius arc longer than
#: 30 m (a box of width W keeps erf(W / (2 sqrt(2) sigma)) of its peak).
#: docs/model/tracks.md section "Smoothing".
DEFAULT_SMOOTHING = 5.0

# Validation limits of a user's line (docs/model/tracks.md, "Validation").
MAX_CSV_BYTES = 4 * 1024 * 1024
MIN_POINTS = 20
MAX_POINTS = 200_000
LENGTH_RANGE = (200.0, 30_000.0)           # [m]
MIN_RADIUS = 5.0                           # [m], after smoothing
DUPLICATE_FRACTION = 0.01                  # segment < 1 % of the median: a duplicate point
CLOSING_FACTOR = 3.0                       # closing gap <= 3 median segments
SPACING_FACTOR = 4.0                       # every segment within [1/4, 4] x the median
MAX_TURN = math.radians(120.0)             # [rad], turn between consecutive segments
STEP_RANGE = (0.1, 10.0)                   # [m]
FINE_STEP = 0.5                            # [m], nominal grid of the smoothing
SMOOTHING_RANGE = (0.0, 100.0)             # [m]
MAX_WIDTH = 50.0                           # [m] per side


@dataclass(frozen=True)
class TrackInfo:
    """One shipped circuit: where its files are and what the source says about it.

    Attributes
    ----------
    id : str
        Lower-case identifier, e.g. ``"brands-hatch"``.
    name : str
        Display name.
    centre_file, race_file : str
        File names in :data:`DATA_DIR` of the centre line (with widths) and race line.
    source_points : int
        Number of points of the centre-line file.
    source_length : float
        Closed polygon length of the centre line, from the data README. [m]
    published_length : float
        Published length of the layout (F1 layout, approximate, data README). [m]
    published_corners : int
        Officially numbered turns of that layout.
    layout : str
        Which layout, and how motorcycle racing differs from it.
    """

    id: str
    name: str
    centre_file: str
    race_file: str
    source_points: int
    source_length: float
    published_length: float
    published_corners: int
    layout: str


#: The shipped circuits, keyed by id (data README; published corner counts are
#: the circuits' own turn numbering of the layout named in ``layout``).
TRACKS = MappingProxyType({t.id: t for t in (
    TrackInfo(id="sepang", name="Sepang International Circuit", centre_file="Sepang.csv",
              race_file="Sepang_raceline.csv", source_points=1108, source_length=5537.4,
              published_length=5543.0, published_corners=15,
              layout="Grand Prix layout (MotoGP uses the same)"),
    TrackInfo(id="brands-hatch", name="Brands Hatch", centre_file="BrandsHatch.csv",
              race_file="BrandsHatch_raceline.csv", source_points=781, source_length=3904.5,
              published_length=3916.0, published_corners=9, layout="GP layout"),
    TrackInfo(id="spielberg", name="Red Bull Ring (Spielberg)", centre_file="Spielberg.csv",
              race_file="Spielberg_raceline.csv", source_points=864, source_length=4315.4,
              published_length=4318.0, published_corners=10,
              layout="F1 layout (MotoGP adds a chicane)"),
    TrackInfo(id="silverstone", name="Silverstone", centre_file="Silverstone.csv",
              race_file="Silverstone_raceline.csv", source_points=1178, source_length=5886.8,
              published_length=5891.0, published_corners=18,
              layout="Grand Prix (Arena) layout, MotoGP 5.9 km"),
    TrackInfo(id="austin", name="Circuit of the Americas (Austin)", centre_file="Austin.csv",
              race_file="Austin_raceline.csv", source_points=1102, source_length=5507.5,
              published_length=5513.0, published_corners=20, layout="Grand Prix layout"),
)})

_ALIASES = {"brandshatch": "brands-hatch", "redbullring": "spielberg", "cota": "austin",
            "circuitoftheamericas": "austin"}
_LINES = ("centre", "race", "custom")


@array_equality
@dataclass(frozen=True, kw_only=True)
class Track:
    """A closed line resampled at uniform arc-length stations.

    The arrays are read-only, shape (n,), station i at ``s[i] = i * step``; the
    line closes from station n-1 back to station 0 (``s = length``).

    Attributes
    ----------
    name : str
        Circuit id (``"sepang"``) or the user's name.
    line : str
        ``"centre"``, ``"race"`` or ``"custom"``.
    source : str
        Origin and credit of the data.
    s : ndarray
        Distance along the line from its first point (s = 0). [m]
    x, y : ndarray
        Position in the source's right-handed planar frame. [m]
    heading : ndarray
        Direction of travel, anticlockwise from +x, continuous (not wrapped),
        smoothed like the curvature. [rad]
    curvature : ndarray
        Signed path curvature d heading / d s, left turns positive, smoothed. [1/m]
    width_right, width_left : ndarray or None
        Distance from the line to the right and left track edges, None when the
        source has none (race lines). [m]
    length : float
        Closed length of the line (arc length of the spline). [m]
    step : float
        Station spacing, the requested step adjusted so that n steps close the lap. [m]
    smoothing : float
        Standard deviation of the Gaussian that smoothed heading and curvature. [m]
    turning : float
        Total heading change over one lap: +2 pi anticlockwise, -2 pi clockwise
        (a figure of eight gives 0). [rad]
    source_length : float or None
        Length the source states for this line, for checking (None if none). [m]
    """

    name: str
    line: str
    source: str
    s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    curvature: np.ndarray
    width_right: np.ndarray | None
    width_left: np.ndarray | None
    length: float
    step: float
    smoothing: float
    turning: float
    source_length: float | None = None

    def __post_init__(self) -> None:
        if self.line not in _LINES:
            raise ValidationError(f"line = {self.line!r}; allowed {', '.join(_LINES)}",
                                  field="line", value=self.line, allowed=", ".join(_LINES))
        n = np.shape(self.s)[0] if np.ndim(self.s) == 1 else 0
        for name in ("s", "x", "y", "heading", "curvature", "width_right", "width_left"):
            val = getattr(self, name)
            if val is None and name.startswith("width"):
                continue
            arr = np.array(val, dtype=float)      # a private copy, then frozen
            if arr.shape != (n,) or n < 3:
                raise ValidationError(f"track {name} has shape {arr.shape}; expected ({n},)",
                                      field=name, value=arr.shape)
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    @property
    def n(self) -> int:
        """Number of stations."""
        return int(self.s.size)

    @property
    def direction(self) -> str:
        """``"anticlockwise"``, ``"clockwise"`` or ``"figure of eight"`` (sign of :attr:`turning`)."""
        k = round(self.turning / (2.0 * math.pi))
        return {1: "anticlockwise", -1: "clockwise"}.get(k, "figure of eight")

    def edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
        """Track edges for a map: the line offset by the widths along its normal.

        Returns
        -------
        tuple of ndarray or None
            ``x_left, y_left, x_right, y_right``, each shape (n,) [m]; None without
            widths (race lines). The left normal is (-sin heading, cos heading).
        """
        if self.width_left is None:
            return None
        nx, ny = -np.sin(self.heading), np.cos(self.heading)
        return (self.x + self.width_left * nx, self.y + self.width_left * ny,
                self.x - self.width_right * nx, self.y - self.width_right * ny)

    @property
    def corner_count(self) -> int:
        """Number of corners :func:`find_corners` finds with its defaults."""
        return int(find_corners(self).apex.size)


@array_equality
@dataclass(frozen=True)
class Corners:
    """Corners of a track found from its curvature, in lap order (arrays of shape (k,)).

    Attributes
    ----------
    start, apex, end : ndarray
        Distance s where the corner begins, where |curvature| peaks,
        and where it ends (``end < start`` when the corner spans s = 0). [m]
    curvature : ndarray
        Signed curvature at the apex. [1/m]
    angle : ndarray
        Signed heading change through the corner, left positive. [rad]
    """

    start: np.ndarray
    apex: np.ndarray
    end: np.ndarray
    curvature: np.ndarray
    angle: np.ndarray


# ---------------------------------------------------------------- reading files

def _fail(message: str, *, field: str = "track csv", value: object = None,
          unit: str | None = None, allowed: str | None = None) -> ValidationError:
    return ValidationError(message, field=field, value=value, unit=unit, allowed=allowed)


def _parse_csv(data: str | bytes) -> tuple[np.ndarray, np.ndarray | None]:
    """Points (m, 2) and widths (m, 2: right, left) or None from CSV text."""
    if isinstance(data, (bytes, bytearray, memoryview)):
        raw = bytes(data)
        if len(raw) > MAX_CSV_BYTES:
            raise _fail(f"track file is {len(raw)} bytes; allowed at most {MAX_CSV_BYTES}",
                        value=len(raw), unit="byte", allowed=f"<= {MAX_CSV_BYTES}")
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise _fail(f"track file is not UTF-8 text (byte {exc.start}); "
                        "allowed: a CSV text file with columns x_m, y_m",
                        allowed="UTF-8 CSV text") from None
    elif isinstance(data, str):
        text = data.lstrip("\ufeff")
        if len(text) > MAX_CSV_BYTES:
            raise _fail(f"track file is {len(text)} characters; allowed at most {MAX_CSV_BYTES}",
                        value=len(text), allowed=f"<= {MAX_CSV_BYTES}")
    else:
        raise _fail(f"track file must be text or bytes, not {type(data).__name__}",
                    value=type(data).__name__, allowed="str or bytes")
    if "\x00" in text:
        raise _fail("track file is not text (contains NUL bytes); allowed: a CSV text file "
                    "with columns x_m, y_m", allowed="UTF-8 CSV text")

    lines = [(i + 1, ln.strip()) for i, ln in enumerate(text.splitlines())]
    lines = [(i, ln) for i, ln in lines if ln]
    # The header is the first line that is not a row of numbers; a '#' line counts as
    # the header only if it names an x column (else it is a comment).
    columns = None
    for j, (_, ln) in enumerate(lines):
        body = ln.lstrip("#").strip()
        if _is_number_row(body) and not ln.startswith("#"):
            break
        cells = [c.strip().lower() for c in body.split(",")]
        if not ln.startswith("#") or "x_m" in cells or "x" in cells:
            columns = cells
            del lines[j]
            break
    lines = [(i, ln) for i, ln in lines if not ln.startswith("#")]
    if lines and "," not in lines[0][1] and (columns is None or len(columns) == 1):
        lineno, ln = lines[0]
        raise _fail(f"track file line {lineno} ({ln[:40]!r}) has no comma; allowed: "
                    "comma-separated values x_m,y_m", value=ln[:40], allowed="comma-separated values")
    if columns is None:
        ncol = len(lines[0][1].split(",")) if lines else 2
        columns = ["x_m", "y_m", "w_tr_right_m", "w_tr_left_m"][:ncol] if ncol in (2, 4) \
            else ["x_m", "y_m"] + [f"col{k}" for k in range(3, ncol + 1)]
    names = {"x_m": ("x_m", "x"), "y_m": ("y_m", "y")}
    idx = {}
    for key, options in names.items():
        hits = [columns.index(c) for c in options if c in columns]
        if not hits:
            raise _fail(f"track file has no column {key} (columns found: {', '.join(columns)}); "
                        "allowed: a header with x_m, y_m [, w_tr_right_m, w_tr_left_m] or "
                        "no header and x, y in the first two columns",
                        value=columns, allowed="columns x_m, y_m")
        idx[key] = hits[0]
    has_w = "w_tr_right_m" in columns and "w_tr_left_m" in columns
    if len(lines) > MAX_POINTS + 1:
        raise _fail(f"track file has {len(lines)} points; allowed at most {MAX_POINTS}",
                    value=len(lines), allowed=f"<= {MAX_POINTS} points")
    if len(lines) < MIN_POINTS:
        raise _fail(f"track file has {len(lines)} points; allowed at least {MIN_POINTS}",
                    value=len(lines), allowed=f">= {MIN_POINTS} points")
    ncol = len(columns)
    rows = [ln.split(",") for _, ln in lines]
    for (lineno, ln), row in zip(lines, rows):
        if len(row) != ncol:
            raise _fail(f"track file line {lineno} has {len(row)} values; expected {ncol} "
                        f"({', '.join(columns)})", value=ln, allowed=f"{ncol} values")
    try:
        table = np.array(rows, dtype=float)
    except ValueError:
        for (lineno, ln), row in zip(lines, rows):
            for cell in row:
                try:
                    float(cell)
                except ValueError:
                    raise _fail(f"track file line {lineno}: {cell.strip()!r} is not a number",
                                value=cell.strip(), allowed="decimal numbers") from None
        raise
    use = [idx["x_m"], idx["y_m"]] + ([columns.index("w_tr_right_m"),
                                       columns.index("w_tr_left_m")] if has_w else [])
    table = table[:, use]
    bad = ~np.isfinite(table)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise _fail(f"track file line {lines[r][0]}: {columns[use[c]]} = {table[r, c]} "
                    "is not a finite number", value=float(table[r, c]), allowed="finite numbers")
    return table[:, :2], (table[:, 2:] if has_w else None)


def _is_number_row(text: str) -> bool:
    try:
        [float(c) for c in text.split(",")]
    except ValueError:
        return False
    return True


@lru_cache(maxsize=None)
def _read_shipped(filename: str) -> tuple[np.ndarray, np.ndarray | None]:
    path = DATA_DIR / filename
    xy, w = _parse_csv(path.read_bytes())
    xy.flags.writeable = False
    if w is not None:
        w.flags.writeable = False
    return xy, w


# ---------------------------------------------------------------- geometry

def _check_points(xy: np.ndarray, widths: np.ndarray | None) -> tuple[np.ndarray, np.ndarray | None]:
    """Apply the validation rules of docs/model/tracks.md; drop a repeated closing point."""
    if xy.shape[0] > MAX_POINTS + 1:
        raise _fail(f"track has {xy.shape[0]} points; allowed at most {MAX_POINTS}",
                    value=xy.shape[0], allowed=f"<= {MAX_POINTS} points")
    if not np.isfinite(xy).all():
        i = int(np.argwhere(~np.isfinite(xy))[0, 0])
        raise _fail(f"track point {i} = {xy[i].tolist()} is not finite", field="x, y",
                    value=xy[i].tolist(), unit="m", allowed="finite numbers")
    seg = np.hypot(*np.diff(xy, axis=0).T)
    med = float(np.median(seg)) if seg.size else 0.0
    if xy.shape[0] >= 2 and np.hypot(*(xy[-1] - xy[0])) <= DUPLICATE_FRACTION * med:
        xy = xy[:-1]                               # explicitly closed: last point repeats the first
        widths = None if widths is None else widths[:-1]
        seg = seg[:-1]
    if xy.shape[0] < MIN_POINTS:
        raise _fail(f"track has {xy.shape[0]} distinct points; allowed at least {MIN_POINTS}",
                    value=xy.shape[0], allowed=f">= {MIN_POINTS} points")
    if med <= 0.0:
        raise _fail("track points are all duplicates of one another", field="x, y", unit="m")
    dup = np.flatnonzero(seg <= DUPLICATE_FRACTION * med)
    if dup.size:
        i = int(dup[0])
        raise _fail(f"track points {i} and {i + 1} are duplicates ({seg[i]:.3g} m apart, "
                    f"median spacing {med:.3g} m); allowed: consecutive points at least "
                    f"{DUPLICATE_FRACTION:.0%} of the median spacing apart",
                    field="x, y", value=float(seg[i]), unit="m",
                    allowed=f"> {DUPLICATE_FRACTION * med:.3g}")
    gap = float(np.hypot(*(xy[-1] - xy[0])))
    if gap > CLOSING_FACTOR * med:
        raise _fail(f"track is not closed: the last point is {gap:.4g} m from the first, "
                    f"{gap / med:.3g} times the median spacing {med:.3g} m; allowed at most "
                    f"{CLOSING_FACTOR:g} times (end the file near its first point)",
                    field="x, y", value=gap, unit="m", allowed=f"<= {CLOSING_FACTOR * med:.4g}")
    seg_all = np.append(seg, gap)                  # the closing segment is part of the line
    ratio = seg_all / med
    worst = int(np.argmax(np.maximum(ratio, 1.0 / ratio)))
    if not (1.0 / SPACING_FACTOR <= ratio[worst] <= SPACING_FACTOR):
        pair = (f"points {worst} and {worst + 1}" if worst < seg.size
                else f"the last point ({seg.size}) and the first")
        raise _fail(f"track spacing is far from uniform: {pair} are "
                    f"{seg_all[worst]:.4g} m apart, {ratio[worst]:.3g} times the median spacing "
                    f"{med:.3g} m; allowed {1 / SPACING_FACTOR:g} to {SPACING_FACTOR:g} times",
                    field="x, y", value=float(seg_all[worst]), unit="m",
                    allowed=f"[{med / SPACING_FACTOR:.3g}, {med * SPACING_FACTOR:.3g}]")
    closed = np.vstack([xy, xy[:1]])
    d = np.diff(closed, axis=0)
    d_next = np.roll(d, -1, axis=0)
    turn = np.abs(np.arctan2(d[:, 0] * d_next[:, 1] - d[:, 1] * d_next[:, 0],
                             np.einsum("ij,ij->i", d, d_next)))
    worst = int(np.argmax(turn))
    if turn[worst] > MAX_TURN:
        i = (worst + 1) % xy.shape[0]
        raise _fail(f"track reverses direction at point {i}: the line turns "
                    f"{math.degrees(turn[worst]):.0f} deg there; allowed at most "
                    f"{math.degrees(MAX_TURN):.0f} deg between consecutive segments "
                    "(points out of order or a spike)", field="x, y",
                    value=float(turn[worst]), unit="rad", allowed=f"<= {MAX_TURN:.3g}")
    total = float(seg.sum() + gap)
    if not (LENGTH_RANGE[0] <= total <= LENGTH_RANGE[1]):
        hint = " (x_m, y_m must be metres, not degrees)" if total < LENGTH_RANGE[0] else ""
        raise _fail(f"track length {total:.4g} m is outside {LENGTH_RANGE[0]:g} to "
                    f"{LENGTH_RANGE[1]:g} m{hint}", field="length", value=total, unit="m",
                    allowed=f"[{LENGTH_RANGE[0]:g}, {LENGTH_RANGE[1]:g}] m")
    if widths is not None:
        badw = ~((widths > 0.0) & (widths <= MAX_WIDTH))
        if badw.any():
            i, c = np.argwhere(badw)[0]
            side = ("w_tr_right_m", "w_tr_left_m")[c]
            raise _fail(f"track point {i}: {side} = {widths[i, c]:g} m; allowed (0, {MAX_WIDTH:g}] m",
                        field=side, value=float(widths[i, c]), unit="m",
                        allowed=f"(0, {MAX_WIDTH:g}]")
    return xy, widths


def _check_scalar(name: str, value: float, lo: float, hi: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and lo <= v <= hi):
        raise ValidationError(f"{name} = {value!r} m; allowed [{lo:g}, {hi:g}] m",
                              field=name, value=value, unit="m", allowed=f"[{lo:g}, {hi:g}]")
    return v


def _gaussian(n: int, ds: float, sigma: float) -> np.ndarray:
    """Transfer function (rfft bins) of a periodic Gaussian of standard deviation sigma [m]."""
    k = 2.0 * np.pi * np.fft.rfftfreq(n, ds)
    return np.exp(-0.5 * (k * sigma) ** 2)


def _build(xy: np.ndarray, widths: np.ndarray | None, *, name: str, line: str, source: str,
           step: float, smoothing: float, source_length: float | None) -> Track:
    """Spline, resample, smooth (docs/model/tracks.md, "Resampling" and "Curvature")."""
    closed = np.vstack([xy, xy[:1]])
    chord = np.hypot(*np.diff(closed, axis=0).T)
    t = np.concatenate([[0.0], np.cumsum(chord)])
    spline = CubicSpline(t, closed, bc_type="periodic")
    # Arc length s(t) by the trapezoid rule on 16 sub-intervals per segment (relative
    # error ~1e-7 for the shipped 5 m spacing), then t(s) by linear interpolation.
    sub = 16
    tf = (t[:-1, None] + chord[:, None] * (np.arange(sub) / sub)[None, :]).ravel()
    tf = np.append(tf, t[-1])
    speed = np.hypot(*spline(tf, 1).T)
    sf = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(tf))])
    length = float(sf[-1])
    n = max(int(round(length / step)), MIN_POINTS)
    ds = length / n
    s = ds * np.arange(n)
    # Curvature and heading on a grid m times finer than the stations (<= 0.525 m), so
    # that sampling the spline's curvature (whose slope jumps at every source point)
    # does not alias into the smoothed result, and the heading unwraps safely; the
    # stations take every m-th value.
    m = max(1, math.ceil(ds / FINE_STEP - 0.05))    # 1.00003 m -> 2, not 3
    nf = n * m
    sfine = (ds / m) * np.arange(nf)
    tfine = np.interp(sfine, sf, tf)
    d1 = spline(tfine, 1)
    d2 = spline(tfine, 2)
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(d1[:, 0], d1[:, 1]) ** 3
    psi = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
    closing = (psi[0] - psi[-1] + np.pi) % (2.0 * np.pi) - np.pi
    turning = 2.0 * np.pi * round((psi[-1] + closing - psi[0]) / (2.0 * np.pi))
    if smoothing > 0.0:
        g = _gaussian(nf, ds / m, smoothing)
        kappa = np.fft.irfft(g * np.fft.rfft(kappa), nf)
        trend = turning * sfine / length            # heading minus its trend is periodic
        psi = np.fft.irfft(g * np.fft.rfft(psi - trend), nf) + trend
    worst = int(np.argmax(np.abs(kappa)))         # on the fine grid: no spike between stations
    if abs(kappa[worst]) * MIN_RADIUS > 1.0:
        raise _fail(f"track has a radius of {1.0 / abs(kappa[worst]):.3g} m at "
                    f"s = {sfine[worst]:.0f} m after {smoothing:g} m smoothing; allowed at least "
                    f"{MIN_RADIUS:g} m (check for spikes or reversed points)", field="curvature",
                    value=float(1.0 / abs(kappa[worst])), unit="m", allowed=f">= {MIN_RADIUS:g}")
    kappa, psi, tt = kappa[::m], psi[::m], tfine[::m]
    pos = spline(tt)
    if widths is not None:
        wext = np.vstack([widths, widths[:1]])
        widths = np.stack([np.interp(tt, t, wext[:, 0]), np.interp(tt, t, wext[:, 1])])
    return Track(name=name, line=line, source=source, s=s, x=pos[:, 0], y=pos[:, 1],
                 heading=psi, curvature=kappa,
                 width_right=None if widths is None else widths[0],
                 width_left=None if widths is None else widths[1],
                 length=length, step=ds, smoothing=float(smoothing), turning=float(turning),
                 source_length=source_length)


# ---------------------------------------------------------------- public API

def list_tracks() -> tuple[TrackInfo, ...]:
    """The shipped circuits in display order.

    Returns
    -------
    tuple of TrackInfo
        One entry per circuit of :data:`TRACKS` (data README, motodyn_core/data/tracks).
    """
    return tuple(TRACKS.values())


def _track_id(name: str) -> str:
    key = re.sub(r"[^a-z0-9]", "", str(name).lower())
    for tid in TRACKS:
        if key == tid.replace("-", ""):
            return tid
    if key in _ALIASES:
        return _ALIASES[key]
    allowed = ", ".join(TRACKS)
    raise ValidationError(f"track {name!r} is not shipped; allowed {allowed}",
                          field="track", value=name, allowed=allowed)


def load_track(name: str, line: str = "centre", step: float = 1.0,
               smoothing: float = DEFAULT_SMOOTHING) -> Track:
    """Load a shipped circuit, closed and resampled at a uniform step.

    Parameters
    ----------
    name : str
        Circuit id, case and punctuation ignored: ``"sepang"``, ``"Brands Hatch"``,
        ``"brands-hatch"``, ``"spielberg"`` (or ``"red bull ring"``), ``"silverstone"``,
        ``"austin"`` (or ``"COTA"``).
    line : str
        ``"centre"`` (centre line with widths) or ``"race"`` (TUMFTM's minimum-curvature
        line for a car, no widths).
    step : float
        Requested station spacing, adjusted so that a whole number of steps closes the
        lap. [m] Allowed [0.1, 10].
    smoothing : float
        Standard deviation of the periodic Gaussian applied to heading and curvature
        along the arc; 0 keeps the spline's curvature. [m] Allowed [0, 100].
        Default :data:`DEFAULT_SMOOTHING` (5 m, docs/model/tracks.md "Smoothing").

    Returns
    -------
    Track
        Stations of shape (n,), n = round(length / step).

    Raises
    ------
    ValidationError
        Unknown name or line, step or smoothing out of range, or a shipped file whose
        closed length is more than 0.5 % from the data README's.
    """
    tid = _track_id(name)
    if line not in ("centre", "race"):
        raise ValidationError(f"line = {line!r}; allowed centre, race", field="line",
                              value=line, allowed="centre, race")
    step = _check_scalar("step", step, *STEP_RANGE)
    smoothing = _check_scalar("smoothing", smoothing, *SMOOTHING_RANGE)
    return _load_cached(tid, line, step, smoothing)


@lru_cache(maxsize=32)
def _load_cached(tid: str, line: str, step: float, smoothing: float) -> Track:
    info = TRACKS[tid]
    xy, w = _read_shipped(info.centre_file if line == "centre" else info.race_file)
    xy, w = _check_points(xy, w)
    track = _build(xy, w, name=tid, line=line, source=CREDIT, step=step, smoothing=smoothing,
                   source_length=info.source_length if line == "centre" else None)
    if line == "centre" and abs(track.length / info.source_length - 1.0) > 0.005:
        raise ValidationError(f"{info.centre_file}: closed length {track.length:.1f} m differs "
                              f"from the source's {info.source_length} m by more than 0.5 %",
                              field="track", value=track.length, unit="m")
    return track


def track_from_xy(x, y, *, widths_right=None, widths_left=None, name: str = "custom",
                  source: str = "user file", step: float = 1.0,
                  smoothing: float = DEFAULT_SMOOTHING) -> Track:
    """A track from the points of a closed line, validated like a user's CSV.

    Parameters
    ----------
    x, y : array_like
        Points along the line in the direction of travel, shape (m,), m >= 20; the
        line closes from the last point back to the first (a repeated first point at
        the end is accepted and dropped). [m]
    widths_right, widths_left : array_like, optional
        Distance from each point to the right and left track edges, shape (m,). [m]
    name : str
        Name stored in the track.
    source : str
        Origin of the data, stored in the track.
    step : float
        Requested station spacing. [m] Allowed [0.1, 10].
    smoothing : float
        Standard deviation of the curvature's Gaussian smoothing. [m] Allowed [0, 100].

    Returns
    -------
    Track
        ``line = "custom"``.

    Raises
    ------
    ValidationError
        For the rules of docs/model/tracks.md "Validation" (too few points, non-finite
        values, duplicate consecutive points, not closed, non-uniform spacing, length
        outside 200 m to 30 km, radius below 5 m after smoothing).
    """
    try:
        xy = np.column_stack([np.asarray(x, dtype=float).ravel(), np.asarray(y, dtype=float).ravel()])
    except (TypeError, ValueError):
        raise ValidationError("x and y must be numbers of equal length", field="x, y",
                              unit="m") from None
    widths = None
    if (widths_right is None) != (widths_left is None):
        raise ValidationError("give both widths_right and widths_left or neither",
                              field="widths_right, widths_left", unit="m")
    if widths_right is not None:
        widths = np.column_stack([np.asarray(widths_right, dtype=float).ravel(),
                                  np.asarray(widths_left, dtype=float).ravel()])
        if widths.shape != xy.shape or not np.isfinite(widths).all():
            raise ValidationError("track widths must be finite, one pair per point",
                                  field="widths_right, widths_left", unit="m")
    step = _check_scalar("step", step, *STEP_RANGE)
    smoothing = _check_scalar("smoothing", smoothing, *SMOOTHING_RANGE)
    xy, widths = _check_points(xy, widths)
    return _build(xy, widths, name=name, line="custom", source=source, step=step,
                  smoothing=smoothing, source_length=None)


def track_from_csv(data: str | bytes, name: str = "custom", step: float = 1.0,
                   smoothing: float = DEFAULT_SMOOTHING) -> Track:
    """A user's own track from CSV text.

    The file has columns ``x_m, y_m`` and optionally ``w_tr_right_m, w_tr_left_m``
    (the shipped files' form, header ``# x_m,y_m,w_tr_right_m,w_tr_left_m``). The
    header line is optional (with or without ``#``); without one, the first two
    columns are x, y and a fourth-column file is read as the shipped files are.
    Other lines starting with ``#`` are comments.

    Parameters
    ----------
    data : str or bytes
        The file's content, UTF-8, at most 4 MiB.
    name : str
        Name stored in the track.
    step : float
        Requested station spacing. [m] Allowed [0.1, 10].
    smoothing : float
        Standard deviation of the curvature's Gaussian smoothing. [m] Allowed [0, 100].

    Returns
    -------
    Track
        ``line = "custom"``, widths when the file has both width columns.

    Raises
    ------
    ValidationError
        Not UTF-8 text, too large, missing columns, a value that is not a finite
        number, and every rule of :func:`track_from_xy`.
    """
    xy, widths = _parse_csv(data)
    return track_from_xy(xy[:, 0], xy[:, 1],
                         widths_right=None if widths is None else widths[:, 0],
                         widths_left=None if widths is None else widths[:, 1],
                         name=name, step=step, smoothing=smoothing)


def find_corners(track: Track, min_curvature: float = 1.0 / 300.0,
                 min_angle: float = math.radians(30.0), merge_gap: float = 20.0) -> Corners:
    """Corners: runs of one curvature sign above a threshold that turn far enough.

    Parameters
    ----------
    track : Track
        The line.
    min_curvature : float
        A station belongs to a corner when its |curvature| exceeds this (default
        1/300 m: at 200 km/h a 300 m radius takes 10 m/s^2, near full lean). [1/m]
    min_angle : float
        A corner must turn the heading by at least this much. [rad]
    merge_gap : float
        Two runs of the same sign less than this far apart are one corner (a
        radius that opens briefly mid-corner). [m]

    Returns
    -------
    Corners
        In lap order of their apexes from s = 0.

    Notes
    -----
    Circuits number their turns by convention (a flat-out kink may or may not be a
    turn; a double-apex corner may be one or two). docs/model/tracks.md "Corners"
    compares the counts with the published numbering and says how the defaults
    were chosen.
    """
    for field, value, unit in (("min_curvature", min_curvature, "1/m"),
                               ("min_angle", min_angle, "rad"), ("merge_gap", merge_gap, "m")):
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and value >= 0):
            raise ValidationError(f"{field} = {value!r} {unit}; allowed a finite number >= 0",
                                  field=field, value=value, unit=unit, allowed=">= 0")
    k = track.curvature
    n = k.size
    ds = track.step
    sign = np.where(k > min_curvature, 1, np.where(k < -min_curvature, -1, 0))
    empty = np.zeros(0)
    if np.all(sign == sign[0]):
        if sign[0] == 0:
            return Corners(start=empty, apex=empty, end=empty, curvature=empty, angle=empty)
        i = int(np.argmax(np.abs(k)))
        return Corners(start=np.array([0.0]), apex=track.s[i:i + 1].copy(),
                       end=np.array([track.length]), curvature=k[i:i + 1].copy(),
                       angle=np.array([float(k.sum() * ds)]))
    # Rotate so that station 0 begins a run; runs are then [start, end) index ranges.
    shift = int(np.flatnonzero(sign != np.roll(sign, 1))[0])
    sg = np.roll(sign, -shift)
    kk = np.roll(k, -shift)
    starts = np.flatnonzero(sg != np.roll(sg, 1))
    ends = np.append(starts[1:], n)
    runs = [[a, b, sg[a]] for a, b in zip(starts, ends) if sg[a] != 0]
    merged: list[list[int]] = []
    for run in runs:                  # a few dozen runs per lap
        if merged and merged[-1][2] == run[2] and (run[0] - merged[-1][1]) * ds < merge_gap:
            merged[-1][1] = run[1]
        else:
            merged.append(run)
    if (len(merged) > 1 and merged[0][2] == merged[-1][2]
            and (merged[0][0] + n - merged[-1][1]) * ds < merge_gap):
        merged[0][0] = merged[-1][0] - n          # joins across the rotated origin
        merged.pop()
    csum = np.concatenate([[0.0], np.cumsum(np.concatenate([kk, kk]))]) * ds
    out = []
    for a, b, _ in merged:
        a2, b2 = (a + n, b + n) if a < 0 else (a, b)
        idx = np.arange(a2, b2) % n
        angle = csum[b2] - csum[a2]
        if abs(angle) >= min_angle:
            apex = int(idx[np.argmax(np.abs(kk[idx]))])
            out.append((a2, apex, b2, kk[apex], angle))
    if not out:
        return Corners(start=empty, apex=empty, end=empty, curvature=empty, angle=empty)
    a, apex, b, kap, ang = (np.array(v) for v in zip(*out))
    to_s = lambda i: ((i + shift) % n) * ds  # noqa: E731
    order = np.argsort(to_s(apex), kind="stable")
    return Corners(start=to_s(a)[order], apex=to_s(apex)[order], end=to_s(b)[order],
                   curvature=kap[order].astype(float), angle=ang[order].astype(float))


def sector_bounds(track: Track, n: int = 3) -> np.ndarray:
    """Sector boundaries: the lap cut into n equal distances.

    Parameters
    ----------
    track : Track
        The line.
    n : int
        Number of sectors, 1 to 20. [-]

    Returns
    -------
    ndarray
        Shape (n + 1,): 0, L/n, ..., L. [m] Sector j covers bounds[j] <= s < bounds[j + 1].

    Notes
    -----
    The circuits' official timing lines are not in the source, so the sectors are
    equal thirds (by default), not the official ones.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= 20:
        raise ValidationError(f"sectors n = {n!r}; allowed a whole number 1 to 20",
                              field="n", value=n, allowed="1 to 20")
    return np.linspace(0.0, track.length, int(n) + 1)
