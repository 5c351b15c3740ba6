"""Stability of linear vehicle models against speed: modes, critical speeds, mode shapes, responses.

Generic over any linear, time-invariant model x' = A(v) x + B(v) u given as stacked state
matrices ``A`` of shape (n, k, k), one per forward speed v. The models supply their own state
matrices (:mod:`motodyn_core.whipple`, the Sharp 1971 motorcycle) and a :class:`ModeRules`
saying which state entries are roll, steer, yaw and lateral motion and how their modes are
recognised; everything here is vectorized over speed (one LAPACK call per matrix inside
``numpy.linalg.eig``, no Python loop per speed).

Mode labelling is by physics, not by sort order or nearest-neighbour tracking (tracking fails
at double roots and at 0 + 0i; BicycleParameters PR 117). At every speed, independently:

1. eigenvalues are sorted by real part, |imaginary part| and its sign, so that the two members
   of a conjugate pair (exactly conjugate: LAPACK returns real matrices' pairs so) are adjacent;
2. each :class:`ModeRule`, in the order given, claims the best unclaimed candidate: a conjugate
   pair (``oscillatory=True``) whose damped frequency lies in ``band_hz``, or one real root,
   whose eigenvector's largest coordinate is in ``dominant`` (if given), best by ``prefer``;
3. an oscillatory rule with ``real_pair`` set claims, where no pair qualifies, the two real roots
   best by ``real_pair`` and labels both ``"<name> (real pair)"``: the two real roots a pair is
   born from (bicycle: below v_d the weave is two real roots, which merge at v_d; Meijaard et al.
   2007, Fig. 3 draws them as the weave's parents);
4. whatever is left is labelled ``"<other> 1"``, ``"<other> 2"``, ... by increasing modulus
   (a conjugate pair counts once, both members share the label).

The labels are therefore exact functions of each speed's eigen-decomposition, and double roots
and crossings cannot make them jump from one branch to another. See docs/model/whipple.md.

Time responses (:func:`response`) are exact for inputs that are constant between samples (zero-
order hold): one matrix exponential of the augmented matrix [[A, B], [0, 0]] dt gives the one-
step map, and a parallel prefix scan (log2 N batched products) applies it to the whole input
history without a Python loop per sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ._results import array_equality
from .errors import ValidationError

__all__ = ["Coordinate", "ModeRule", "ModeRules", "Modes", "ModeTrack", "ModeShape", "Crossing",
           "Response", "PREFERENCES", "eigen", "compute_modes", "mode_shape",
           "shape_from_amplitudes",
           "critical_speeds_of", "critical_speed", "response", "time_grid", "step", "pulse",
           "doublet"]

#: Orderings a :class:`ModeRule` may prefer, besides a coordinate's name (largest share of it).
PREFERENCES = ("slowest", "fastest", "least stable", "most stable")

#: Eigenvalue modulus below which a rate coordinate's displacement is taken as its rate [1/s].
_TINY_RATE = 1e-12


# ------------------------------------------------------------------------------------ rules

@dataclass(frozen=True, kw_only=True)
class Coordinate:
    """A physical coordinate seen in the state vector.

    Attributes
    ----------
    name : str
        "roll", "steer", "yaw", "lateral", or any name the model's rules use.
    index : int
        Position of the coordinate, or of its rate, in the state vector.
    rate : bool
        True if the state entry is the coordinate's time derivative (yaw rate for yaw, lateral
        velocity for lateral motion): in a mode x = x0 exp(lambda t) the displacement is the
        entry divided by lambda.
    scale : float
        Typical amplitude used to compare coordinates of different units in dominance tests
        (1 for angles [rad]; a length such as the wheelbase for lateral motion [m]). [unit of
        the coordinate]
    unit : str
        Unit of the coordinate's displacement ("rad", "m").
    """

    name: str
    index: int
    rate: bool = False
    scale: float = 1.0
    unit: str = "rad"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValidationError(f"coordinate name must be a non-empty string, got {self.name!r}",
                                  field="coordinate.name", value=self.name,
                                  allowed="a non-empty string")
        if isinstance(self.index, bool) or not isinstance(self.index, (int, np.integer)) \
                or self.index < 0:
            raise ValidationError(f"coordinate {self.name}: index = {self.index!r} must be a "
                                  "non-negative integer", field="coordinate.index",
                                  value=self.index, allowed="integer >= 0")
        if not (isinstance(self.scale, (int, float)) and math.isfinite(self.scale)
                and self.scale > 0):
            raise ValidationError(f"coordinate {self.name}: scale = {self.scale!r} must be a "
                                  "positive finite number", field="coordinate.scale",
                                  value=self.scale, unit=self.unit, allowed="(0, inf)")


@dataclass(frozen=True, kw_only=True)
class ModeRule:
    """How one named mode is recognised at a single speed.

    Attributes
    ----------
    name : str
        Label given to the mode ("weave", "capsize", "wobble", ...).
    oscillatory : bool
        True: the mode is a conjugate pair; False: one real root.
    band_hz : tuple of float
        (low, high) damped-frequency band of an oscillatory mode, inclusive. [Hz]
    dominant : tuple of str
        If not empty, the eigenvector's largest coordinate (amplitudes divided by their
        :attr:`Coordinate.scale`) must be one of these names.
    prefer : str
        Which qualifying candidate is taken: "slowest" (smallest modulus), "fastest",
        "least stable" (largest real part), "most stable", or a coordinate name (largest share
        of that coordinate in the eigenvector).
    real_pair : str or None
        Oscillatory rules only: where no conjugate pair qualifies, take the two unclaimed real
        roots best by this preference (one of :data:`PREFERENCES` or a coordinate name) and
        label both "<name> (real pair)". None: the mode is simply absent there.
    """

    name: str
    oscillatory: bool
    band_hz: tuple[float, float] = (0.0, math.inf)
    dominant: tuple[str, ...] = ()
    prefer: str = "slowest"
    real_pair: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValidationError(f"mode rule name must be a non-empty string, got {self.name!r}",
                                  field="rule.name", value=self.name, allowed="a non-empty string")
        lo, hi = (tuple(self.band_hz) + (None, None))[:2]
        if len(tuple(self.band_hz)) != 2 or not all(isinstance(b, (int, float)) for b in (lo, hi)) \
                or math.isnan(lo) or math.isnan(hi) or lo < 0 or hi < lo:
            raise ValidationError(f"mode rule {self.name}: band_hz = {self.band_hz!r} must be "
                                  "(low, high) with 0 <= low <= high", field="rule.band_hz",
                                  value=self.band_hz, unit="Hz", allowed="0 <= low <= high")
        object.__setattr__(self, "band_hz", (float(lo), float(hi)))
        object.__setattr__(self, "dominant", tuple(self.dominant))
        if self.real_pair is not None and not self.oscillatory:
            raise ValidationError(f"mode rule {self.name}: real_pair applies to oscillatory "
                                  "modes only", field="rule.real_pair", value=self.real_pair,
                                  allowed="None for a real mode")


@dataclass(frozen=True, kw_only=True)
class ModeRules:
    """A model's coordinates and mode rules (see the module docstring for the algorithm).

    Attributes
    ----------
    coordinates : tuple of Coordinate
        Physical coordinates in the state vector, for dominance tests and mode shapes.
    rules : tuple of ModeRule
        Applied in order; each claims at most one mode per speed.
    other : str
        Stem of the labels of unclaimed eigenvalues ("other 1", "other 2", ...).
    """

    coordinates: tuple[Coordinate, ...]
    rules: tuple[ModeRule, ...]
    other: str = "other"

    def __post_init__(self) -> None:
        object.__setattr__(self, "coordinates", tuple(self.coordinates))
        object.__setattr__(self, "rules", tuple(self.rules))
        names = [c.name for c in self.coordinates]
        if not names or len(set(names)) != len(names):
            raise ValidationError(f"coordinate names must be unique and at least one, got {names}",
                                  field="rules.coordinates", value=names,
                                  allowed="unique names")
        labels = [r.name for r in self.rules]
        if len(set(labels)) != len(labels):
            raise ValidationError(f"mode names must be unique, got {labels}",
                                  field="rules.rules", value=labels, allowed="unique names")
        for r in self.rules:
            for pref in (r.prefer, r.real_pair):
                if pref is not None and pref not in PREFERENCES and pref not in names:
                    raise ValidationError(
                        f"mode rule {r.name}: preference {pref!r} is unknown",
                        field="rule.prefer", value=pref,
                        allowed=", ".join(PREFERENCES + tuple(names)))
            for d in r.dominant:
                if d not in names:
                    raise ValidationError(f"mode rule {r.name}: dominant coordinate {d!r} is not "
                                          "a coordinate", field="rule.dominant", value=d,
                                          allowed=", ".join(names))

    def coordinate(self, name: str) -> Coordinate:
        """The coordinate called ``name``.

        Parameters
        ----------
        name : str
            A coordinate name of this model.
        """
        for c in self.coordinates:
            if c.name == name:
                return c
        raise ValidationError(f"no coordinate {name!r} in this model", field="coordinate",
                              value=name, allowed=", ".join(c.name for c in self.coordinates))


# ------------------------------------------------------------------------------------ eigen

def _state_stack(A, name: str = "state_matrices") -> np.ndarray:
    a = np.asarray(A, dtype=float)
    if a.ndim == 2:
        a = a[None]
    if a.ndim != 3 or a.shape[1] != a.shape[2] or a.shape[1] == 0 or a.shape[0] == 0:
        raise ValidationError(f"{name} must have shape (n, k, k), got {np.shape(A)}",
                              field=name, value=np.shape(A), allowed="shape (n, k, k)")
    if not np.all(np.isfinite(a)):
        raise ValidationError(f"{name} contains non-finite entries", field=name,
                              value="non-finite", allowed="finite numbers")
    return a


def eigen(state_matrices) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and eigenvectors of stacked state matrices, sorted per speed.

    Parameters
    ----------
    state_matrices : array_like, shape (n, k, k) or (k, k)
        State matrices A. [1/s and model units]

    Returns
    -------
    eigenvalues : ndarray of complex, shape (n, k)
        Sorted by real part, then |imaginary part|, then its sign: the two members of a
        conjugate pair are adjacent, negative imaginary part first. [1/s]
    eigenvectors : ndarray of complex, shape (n, k, k)
        ``eigenvectors[i, :, j]`` belongs to ``eigenvalues[i, j]``; unit 2-norm.
    """
    a = _state_stack(state_matrices)
    w, v = np.linalg.eig(a)
    w = w.astype(complex, copy=False)
    order = np.lexsort((w.imag, np.abs(w.imag), w.real), axis=-1)
    w = np.take_along_axis(w, order, axis=1)
    v = np.take_along_axis(v.astype(complex, copy=False), order[:, None, :], axis=2)
    return w, v


def _partners(w: np.ndarray) -> np.ndarray:
    """Index of each eigenvalue's conjugate (itself for a real root), shape (n, k).

    LAPACK returns a real matrix's complex eigenvalues as exactly conjugate pairs, and the
    sort of :func:`eigen` puts the two members side by side, negative imaginary part first.
    """
    k = w.shape[1]
    j = np.arange(k)[None, :]
    return np.where(w.imag < 0, j + 1, np.where(w.imag > 0, j - 1, j))


def _coordinate_amplitudes(w, v, coords) -> np.ndarray:
    """Complex displacement of each coordinate in each mode, shape (n, k, c)."""
    idx = np.array([c.index for c in coords])
    z = np.transpose(v[:, idx, :], (0, 2, 1))  # (n, k, c)
    rate = np.array([c.rate for c in coords])
    if rate.any():
        lam = np.where(np.abs(w) < _TINY_RATE, _TINY_RATE, w)[:, :, None]
        z = np.where(rate[None, None, :], z / lam, z)
    return z


def _score(pref: str, w, share, names) -> np.ndarray:
    if pref == "slowest":
        return -np.abs(w)
    if pref == "fastest":
        return np.abs(w)
    if pref == "least stable":
        return w.real
    if pref == "most stable":
        return -w.real
    return share[:, :, names.index(pref)]


def _label_modes(w, v, rules: ModeRules) -> np.ndarray:
    n, k = w.shape
    coords = rules.coordinates
    names = [c.name for c in coords]
    for c in coords:
        if c.index >= k:
            raise ValidationError(f"coordinate {c.name}: index {c.index} is outside the state "
                                  f"vector of length {k}", field="coordinate.index",
                                  value=c.index, allowed=f"0 to {k - 1}")
    scale = np.array([c.scale for c in coords])
    amp = np.abs(_coordinate_amplitudes(w, v, coords)) / scale
    total = amp.sum(axis=2, keepdims=True)
    share = amp / np.where(total > 0, total, 1.0)
    largest = np.argmax(amp, axis=2)
    partner = _partners(w)
    rows = np.arange(n)
    # codes index `table`: the rules' names, their real pairs, then "other 1".."other k"
    table = [r.name for r in rules.rules] + [f"{r.name} (real pair)" for r in rules.rules] \
        + [f"{rules.other} {i}" for i in range(1, k + 1)]
    codes = np.full((n, k), -1, dtype=np.int16)
    freq = np.abs(w.imag) / (2.0 * math.pi)
    is_real = w.imag == 0.0
    upper = w.imag > 0.0
    modulus = np.abs(w)

    def claim(j, has, code):
        r, j = rows[has], j[has]
        codes[r, j] = code
        codes[r, partner[r, j]] = code

    for i, rule in enumerate(rules.rules):
        ok = codes < 0
        if rule.dominant:
            ok &= np.isin(largest, [names.index(d) for d in rule.dominant])
        if rule.oscillatory:
            lo, hi = rule.band_hz
            cand = ok & upper & (freq >= lo) & (freq <= hi)
        else:
            cand = ok & is_real
        score = np.where(cand, _score(rule.prefer, w, share, names), -np.inf)
        j = np.argmax(score, axis=1)
        has = cand[rows, j]
        claim(j, has, i)
        if rule.real_pair is not None and not has.all():
            cand2 = ok & is_real & ~has[:, None]
            score2 = np.where(cand2, _score(rule.real_pair, w, share, names), -np.inf)
            top = np.argsort(-score2, axis=1, kind="stable")[:, :2]
            both = np.take_along_axis(cand2, top, axis=1).all(axis=1)
            claim(top[:, 0], both, len(rules.rules) + i)
            claim(top[:, 1], both, len(rules.rules) + i)
    # the rest, numbered by increasing modulus, a pair counted once
    rest = (codes < 0) & (w.imag >= 0.0)
    order = np.argsort(np.where(rest, modulus, np.inf), axis=1, kind="stable")
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.broadcast_to(np.arange(k), (n, k)), axis=1)
    r, j = np.nonzero(rest)
    codes[r, j] = 2 * len(rules.rules) + rank[r, j]
    codes[r, partner[r, j]] = codes[r, j]
    width = max(len(x) for x in table)
    return np.array(table, dtype=f"<U{width}")[codes]


# ------------------------------------------------------------------------------------ modes

def _readonly(*arrays):
    for a in arrays:
        a.setflags(write=False)


@array_equality
@dataclass(frozen=True)
class ModeTrack:
    """One named mode at every speed.

    Attributes
    ----------
    name : str
    speeds : ndarray, shape (n,)
        Forward speeds. [m/s]
    present : ndarray of bool, shape (n,)
        Where the mode exists at that speed (under that label).
    eigenvalue : ndarray of complex, shape (n,)
        Its eigenvalue: the member with positive imaginary part of a pair, the larger real part
        of a real pair; NaN + NaN i where ``present`` is False. [1/s]
    column : ndarray of int, shape (n,)
        Column of that eigenvalue in :attr:`Modes.eigenvalues`; -1 where absent.
    real_pair : ndarray of bool, shape (n,)
        Where the mode is present as its two real parent roots ("<name> (real pair)").
    """

    name: str
    speeds: np.ndarray
    present: np.ndarray
    eigenvalue: np.ndarray
    column: np.ndarray
    real_pair: np.ndarray

    @property
    def real(self) -> np.ndarray:
        """Real part (growth rate; negative is stable), shape (n,). [1/s]"""
        return self.eigenvalue.real

    @property
    def frequency_hz(self) -> np.ndarray:
        """Damped frequency |imag| / (2 pi), shape (n,). [Hz]"""
        return np.abs(self.eigenvalue.imag) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """-real / modulus, shape (n,) (see :attr:`Modes.damping_ratio`). [-]"""
        return _damping(self.eigenvalue)


def _damping(w):
    m = np.abs(w)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(m > 0, -w.real / np.where(m > 0, m, 1.0), 0.0)


@array_equality
@dataclass(frozen=True)
class Modes:
    """Eigenvalues, eigenvectors and mode labels of a linear model at every speed.

    Attributes
    ----------
    speeds : ndarray, shape (n,)
        Forward speeds. [m/s]
    eigenvalues : ndarray of complex, shape (n, k)
        Sorted as by :func:`eigen`. [1/s]
    eigenvectors : ndarray of complex, shape (n, k, k)
        ``eigenvectors[i, :, j]`` belongs to ``eigenvalues[i, j]``; unit 2-norm.
    labels : ndarray of str, shape (n, k)
        Mode name of every eigenvalue (both members of a pair share it).
    rules : ModeRules
        The rules the labels come from.
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    labels: np.ndarray
    rules: ModeRules = field(repr=False)

    @property
    def real(self) -> np.ndarray:
        """Real parts, shape (n, k). [1/s]"""
        return self.eigenvalues.real

    @property
    def imag(self) -> np.ndarray:
        """Imaginary parts (damped angular frequencies, signed), shape (n, k). [rad/s]"""
        return self.eigenvalues.imag

    @property
    def frequency_hz(self) -> np.ndarray:
        """Damped frequency |imag| / (2 pi), 0 for real roots, shape (n, k). [Hz]"""
        return np.abs(self.eigenvalues.imag) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratio -real / |lambda|, shape (n, k). [-]

        1 for a decaying real root, -1 for a growing one, 0 on the imaginary axis (and for an
        eigenvalue exactly 0).
        """
        return _damping(self.eigenvalues)

    def names(self) -> tuple[str, ...]:
        """Every label that occurs, rules first (in rule order), then the others."""
        seen = set(np.unique(self.labels).tolist())
        out = []
        for r in self.rules.rules:
            for lab in (r.name, f"{r.name} (real pair)"):
                if lab in seen:
                    out.append(lab)
                    seen.discard(lab)
        return tuple(out) + tuple(sorted(seen, key=lambda s: (len(s), s)))

    def mode(self, name: str, *, real_pair: bool = False) -> ModeTrack:
        """The mode called ``name`` at every speed.

        Parameters
        ----------
        name : str
            A label (a rule's name or "<other> i").
        real_pair : bool
            Also count "<name> (real pair)" as the mode (its larger real root), so that e.g.
            the weave's growth rate is continuous through its birth at a double root.

        Returns
        -------
        ModeTrack
        """
        if not isinstance(name, str):
            raise ValidationError(f"mode name must be a string, got {name!r}", field="mode",
                                  value=name, allowed=", ".join(self.names()))
        w = self.eigenvalues
        main = (self.labels == name) & (w.imag >= 0.0)
        pair = (self.labels == f"{name} (real pair)") if real_pair else np.zeros_like(main)
        if not main.any() and not pair.any() and name not in self.names() \
                and name not in [r.name for r in self.rules.rules]:
            raise ValidationError(f"no mode {name!r} in this model", field="mode", value=name,
                                  allowed=", ".join(self.names()))
        score = np.where(main | pair, w.real, -np.inf)
        # a pair's representative is its positive-imaginary member; rank those first
        score = np.where(main, np.inf, score)
        col = np.argmax(score, axis=1)
        rows = np.arange(w.shape[0])
        present = (main | pair)[rows, col]
        lam = np.where(present, w[rows, col], complex(np.nan, np.nan))
        is_pair = present & pair[rows, col]
        col = np.where(present, col, -1)
        _readonly(present, lam, col, is_pair)
        return ModeTrack(name, self.speeds, present, lam, col, is_pair)


def _speeds_array(speeds, name: str = "speeds", *, positive: bool = False) -> np.ndarray:
    s = np.asarray(speeds, dtype=float)
    if s.ndim > 1:
        raise ValidationError(f"{name} must be a scalar or 1-D, got shape {s.shape}", field=name,
                              value=s.shape, unit="m/s", allowed="scalar or 1-D array")
    bad = ~np.isfinite(s) | ((s <= 0) if positive else (s < 0))
    if bad.any():
        first = s[bad].ravel()[0]
        allowed = "(0, inf) m/s" if positive else "[0, inf) m/s"
        raise ValidationError(f"{name} = {first!r} m/s is out of range: allowed {allowed}",
                              field=name, value=float(first), unit="m/s", allowed=allowed)
    return np.atleast_1d(s)


def compute_modes(speeds, state_matrices, rules: ModeRules) -> Modes:
    """Eigen-decompose stacked state matrices and label every eigenvalue with its mode.

    Parameters
    ----------
    speeds : array_like, shape (n,)
        Forward speeds the matrices belong to. [m/s]
    state_matrices : array_like, shape (n, k, k)
        A(v) at each speed. [model units]
    rules : ModeRules
        The model's coordinates and mode rules.

    Returns
    -------
    Modes
        Arrays are read-only.

    Notes
    -----
    Labelling algorithm: module docstring; for the bicycle, docs/model/whipple.md.
    """
    s = _speeds_array(speeds)
    a = _state_stack(state_matrices)
    if a.shape[0] != s.shape[0]:
        raise ValidationError(f"{s.shape[0]} speeds but {a.shape[0]} state matrices",
                              field="state_matrices", value=a.shape,
                              allowed=f"shape ({s.shape[0]}, k, k)")
    if not isinstance(rules, ModeRules):
        raise ValidationError(f"rules must be ModeRules, got {type(rules).__name__}",
                              field="rules", value=rules, allowed="ModeRules")
    w, v = eigen(a)
    labels = _label_modes(w, v, rules)
    s = s.copy()
    _readonly(s, w, v, labels)
    return Modes(s, w, v, labels, rules)


# ------------------------------------------------------------------------------- mode shape

@array_equality
@dataclass(frozen=True)
class ModeShape:
    """A mode's eigenvector as coordinate magnitudes and phases.

    Attributes
    ----------
    name : str
    speeds : ndarray, shape (n,)
        [m/s]
    coordinates : tuple of str
        Coordinate names, the last axis of ``magnitude`` and ``phase``.
    units : tuple of str
        Each coordinate's unit; magnitudes are in [unit / unit of the reference].
    magnitude : ndarray, shape (n, c)
        |coordinate| / |reference| (the reference is 1). NaN where the mode is absent.
    phase : ndarray, shape (n, c)
        Phase lead over the reference, in (-pi, pi]. [rad] NaN where absent.
    reference : ndarray of str, shape (n,)
        The coordinate each speed's shape is normalised by.
    present : ndarray of bool, shape (n,)
    eigenvalue : ndarray of complex, shape (n,)
        [1/s]
    """

    name: str
    speeds: np.ndarray
    coordinates: tuple[str, ...]
    units: tuple[str, ...]
    magnitude: np.ndarray
    phase: np.ndarray
    reference: np.ndarray
    present: np.ndarray
    eigenvalue: np.ndarray


def mode_shape(modes: Modes, name: str, *, reference: str | None = None,
               real_pair: bool = False) -> ModeShape:
    """Magnitude and phase of each coordinate (roll, steer, yaw, lateral, ...) in a mode.

    Parameters
    ----------
    modes : Modes
        From :func:`compute_modes`.
    name : str
        Mode label.
    reference : str or None
        Coordinate to normalise by (magnitude 1, phase 0). None: at each speed the coordinate
        with the largest scaled amplitude (|z| / :attr:`Coordinate.scale`).
    real_pair : bool
        As in :meth:`Modes.mode`.

    Returns
    -------
    ModeShape
        Displacements of rate coordinates are the eigenvector entry divided by the eigenvalue
        (x = x0 exp(lambda t)).
    """
    track = modes.mode(name, real_pair=real_pair)
    coords = modes.rules.coordinates
    cnames = [c.name for c in coords]
    n = modes.speeds.shape[0]
    rows = np.arange(n)
    col = np.where(track.present, track.column, 0)
    w = modes.eigenvalues[rows, col][:, None]
    vec = modes.eigenvectors[rows, :, col][:, :, None]  # (n, k, 1)
    z = _coordinate_amplitudes(w, vec, coords)[:, 0, :]  # (n, c)
    return shape_from_amplitudes(track, z, tuple(cnames), tuple(c.unit for c in coords),
                                 np.array([c.scale for c in coords]), reference=reference)


def shape_from_amplitudes(track: ModeTrack, amplitudes, coordinates: tuple[str, ...],
                          units: tuple[str, ...], scales, *,
                          reference: str | None = None) -> ModeShape:
    """Normalise a mode's complex coordinate amplitudes into a :class:`ModeShape`.

    For models whose physical coordinates are not all states (the bicycle's yaw and lateral
    motion follow from its steer by kinematics); :func:`mode_shape` uses it too.

    Parameters
    ----------
    track : ModeTrack
        The mode (its speeds, presence and eigenvalue).
    amplitudes : array_like of complex, shape (n, c)
        Complex displacement of each coordinate in the mode at each speed. [coordinate units]
    coordinates : tuple of str
        The c coordinate names.
    units : tuple of str
        Their units.
    scales : array_like, shape (c,)
        Typical amplitudes for choosing the largest coordinate. [coordinate units]
    reference : str or None
        Coordinate to normalise by; None: the largest scaled amplitude at each speed.

    Returns
    -------
    ModeShape
    """
    z = np.asarray(amplitudes, dtype=complex)
    scale = np.asarray(scales, dtype=float)
    n = z.shape[0]
    rows = np.arange(n)
    if reference is not None and reference not in coordinates:
        raise ValidationError(f"reference {reference!r} is not a coordinate", field="reference",
                              value=reference, allowed=", ".join(coordinates))
    if reference is None:
        ref = np.argmax(np.abs(z) / scale, axis=1)
    else:
        ref = np.full(n, coordinates.index(reference))
    zr = z[rows, ref][:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(np.abs(zr) > 0, z / np.where(np.abs(zr) > 0, zr, 1.0), np.nan)
    rel = np.where(track.present[:, None], rel, np.nan)
    mag = np.abs(rel)
    ph = np.angle(rel)
    ph = np.where(ph <= -math.pi, ph + 2 * math.pi, ph)
    refname = np.array(coordinates)[ref]
    _readonly(mag, ph, refname)
    return ModeShape(track.name, track.speeds, tuple(coordinates), tuple(units), mag, ph,
                     refname, track.present, track.eigenvalue)


# --------------------------------------------------------------------------- critical speeds

@dataclass(frozen=True)
class Crossing:
    """A mode's real part crossing zero.

    Attributes
    ----------
    mode : str
    speed : float
        [m/s]
    becomes : str
        "stable" (real part falls through zero) or "unstable" (rises through zero).
    eigenvalue : complex
        The mode's eigenvalue at that speed (real part ~ 0). [1/s]
    """

    mode: str
    speed: float
    becomes: str
    eigenvalue: complex


def critical_speeds_of(state_matrix: Callable[[np.ndarray], np.ndarray], rules: ModeRules,
                       mode: str, speeds, *, real_pair: bool = True,
                       xtol: float = 1e-13) -> tuple[Crossing, ...]:
    """Every speed in the grid's range where a mode's real part crosses zero.

    Parameters
    ----------
    state_matrix : callable
        ``state_matrix(v)`` with v of shape (m,) [m/s] returns A of shape (m, k, k).
    rules : ModeRules
        The model's mode rules.
    mode : str
        Mode label ("weave", "capsize", "wobble").
    speeds : array_like, shape (n,)
        Strictly increasing bracketing grid. [m/s] A crossing is found where the mode is present
        at two neighbouring grid speeds with real parts of opposite sign (or one exactly 0):
        make the grid fine enough that no two crossings share an interval.
    real_pair : bool
        Count the mode's real-pair parents as the mode (their larger root), see
        :meth:`Modes.mode`.
    xtol : float
        Absolute tolerance of the refined speed (scipy.optimize.brentq). [m/s]

    Returns
    -------
    tuple of Crossing
        Ascending in speed; empty where the mode does not cross.

    Notes
    -----
    Grid bracketing, then Brent's method on the real part of the labelled mode at single speeds.
    """
    from scipy.optimize import brentq

    grid = _speeds_array(speeds)
    if grid.size < 2 or np.any(np.diff(grid) <= 0):
        raise ValidationError("speeds must be a strictly increasing grid of at least 2 speeds",
                              field="speeds", value=grid.tolist()[:5], unit="m/s",
                              allowed="strictly increasing, >= 2 values")
    if not (isinstance(xtol, (int, float)) and xtol > 0 and math.isfinite(xtol)):
        raise ValidationError(f"xtol = {xtol!r} must be positive", field="xtol", value=xtol,
                              unit="m/s", allowed="(0, inf)")
    track = compute_modes(grid, state_matrix(grid), rules).mode(mode, real_pair=real_pair)
    re = track.real

    def at(v: float) -> complex:
        t = compute_modes([v], state_matrix(np.array([v])), rules).mode(mode,
                                                                          real_pair=real_pair)
        if not t.present[0]:
            raise ValidationError(f"mode {mode!r} is absent at {v!r} m/s inside a bracketing "
                                  "interval; use a finer speed grid", field="speeds", value=v,
                                  unit="m/s", allowed="a grid on which the mode is continuous")
        return complex(t.eigenvalue[0])

    out = []
    both = track.present[:-1] & track.present[1:]
    sign = np.sign(re)
    idx = np.nonzero(both & (sign[:-1] * sign[1:] <= 0) & (sign[:-1] != sign[1:]))[0]
    for i in idx:
        a, b = grid[i], grid[i + 1]
        if re[i] == 0.0:
            v = a
        elif re[i + 1] == 0.0:
            v = b
        else:
            v = brentq(lambda x: at(x).real, a, b, xtol=xtol, rtol=4 * np.finfo(float).eps,
                       maxiter=200)
        if out and out[-1].speed == v:
            continue
        becomes = "stable" if re[i + 1] < re[i] else "unstable"
        out.append(Crossing(mode, float(v), becomes, at(float(v))))
    return tuple(out)


def critical_speed(state_matrix: Callable[[np.ndarray], np.ndarray], rules: ModeRules,
                   mode: str, speeds, *, becomes: str, real_pair: bool = True,
                   xtol: float = 1e-13) -> float | None:
    """The lowest speed where ``mode`` becomes stable (or unstable); None if none in range.

    Parameters
    ----------
    state_matrix, rules, mode, speeds, real_pair, xtol
        As in :func:`critical_speeds_of`.
    becomes : str
        "stable" (e.g. the weave speed) or "unstable" (the capsize and wobble speeds).

    Returns
    -------
    float or None
        [m/s]
    """
    if becomes not in ("stable", "unstable"):
        raise ValidationError(f"becomes = {becomes!r} must be 'stable' or 'unstable'",
                              field="becomes", value=becomes, allowed="stable, unstable")
    for c in critical_speeds_of(state_matrix, rules, mode, speeds, real_pair=real_pair,
                                xtol=xtol):
        if c.becomes == becomes:
            return c.speed
    return None


# -------------------------------------------------------------------------------- responses

@array_equality
@dataclass(frozen=True)
class Response:
    """Time response of x' = A x + B u.

    Attributes
    ----------
    time : ndarray, shape (N,)
        [s]
    states : ndarray, shape (N, k)
        x at each time. [model units]
    inputs : ndarray, shape (N, m)
        u, held constant from each sample to the next. [model units, e.g. N m]
    """

    time: np.ndarray
    states: np.ndarray
    inputs: np.ndarray


def _time(t) -> tuple[np.ndarray, float]:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise ValidationError("time must be a finite 1-D grid of at least 2 samples", field="time",
                              value=np.shape(t), unit="s", allowed="finite, 1-D, >= 2 samples")
    steps = np.diff(t)
    dt = float(t[-1] - t[0]) / (t.size - 1)
    if dt <= 0 or np.max(np.abs(steps - dt)) > 1e-9 * max(dt, abs(t[-1])):
        raise ValidationError("time must be uniformly spaced and increasing", field="time",
                              value=f"steps {steps.min():g} to {steps.max():g} s", unit="s",
                              allowed="uniform positive step")
    return t, dt


def response(state_matrix, input_matrix, inputs, time, *, initial=None) -> Response:
    """Exact response of x' = A x + B u to an input held constant between samples.

    Parameters
    ----------
    state_matrix : array_like, shape (k, k)
        A. [1/s, model units]
    input_matrix : array_like, shape (k, m)
        B. [model units]
    inputs : array_like, shape (N,) or (N, m)
        u at each time; u[i] acts on [time[i], time[i+1]). A 1-D array needs m = 1.
        [e.g. N m]
    time : array_like, shape (N,)
        Uniform, increasing sample times. [s]
    initial : array_like, shape (k,), optional
        x at time[0]; zero by default.

    Returns
    -------
    Response

    Notes
    -----
    Zero-order hold: exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]] (Van Loan 1978), then
    x[i+1] = Ad x[i] + Bd u[i], evaluated as an inclusive prefix scan
    x[i] = sum_{l <= i} Ad^(i-l) s[l] (s[0] = x[0], s[l] = Bd u[l-1]) in log2(N) doubling
    steps, each one batched matrix product over all samples.
    """
    from scipy.linalg import expm

    a = np.asarray(state_matrix, dtype=float)
    b = np.asarray(input_matrix, dtype=float)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or not np.all(np.isfinite(a)):
        raise ValidationError(f"state_matrix must be a finite (k, k) array, got shape {a.shape}",
                              field="state_matrix", value=a.shape, allowed="finite, (k, k)")
    k = a.shape[0]
    if b.ndim == 1:
        b = b[:, None]
    if b.ndim != 2 or b.shape[0] != k or not np.all(np.isfinite(b)):
        raise ValidationError(f"input_matrix must be a finite ({k}, m) array, got shape "
                              f"{np.shape(input_matrix)}", field="input_matrix",
                              value=np.shape(input_matrix), allowed=f"finite, ({k}, m)")
    m = b.shape[1]
    t, dt = _time(time)
    u = np.asarray(inputs, dtype=float)
    if u.ndim == 1 and m == 1:
        u = u[:, None]
    if u.shape != (t.size, m) or not np.all(np.isfinite(u)):
        raise ValidationError(f"inputs must be finite with shape ({t.size}, {m}), got "
                              f"{np.shape(inputs)}", field="inputs", value=np.shape(inputs),
                              allowed=f"finite, ({t.size}, {m})")
    x0 = np.zeros(k) if initial is None else np.asarray(initial, dtype=float)
    if x0.shape != (k,) or not np.all(np.isfinite(x0)):
        raise ValidationError(f"initial must be a finite state of length {k}", field="initial",
                              value=np.shape(initial), allowed=f"finite, shape ({k},)")
    aug = np.zeros((k + m, k + m))
    aug[:k, :k] = a * dt
    aug[:k, k:] = b * dt
    phi = expm(aug)
    ad, bd = phi[:k, :k], phi[:k, k:]
    s = np.empty((t.size, k))
    s[0] = x0
    s[1:] = u[:-1] @ bd.T
    p = ad
    d = 1
    while d < t.size:
        s[d:] += s[:-d] @ p.T
        p = p @ p
        d *= 2
    t, u = t.copy(), u.copy()
    _readonly(t, s, u)
    return Response(t, s, u)


def time_grid(duration, step_s) -> np.ndarray:
    """Uniform sample times 0, step, ..., duration.

    Parameters
    ----------
    duration : float
        Last sample time; rounded to a whole number of steps. [s]
    step_s : float
        Sample interval (0.001 for 1 kHz). [s]

    Returns
    -------
    ndarray, shape (N,)
        [s]
    """
    for name, val in (("duration", duration), ("step_s", step_s)):
        if isinstance(val, bool) or not isinstance(val, (int, float, np.floating)) \
                or not math.isfinite(val) or val <= 0:
            raise ValidationError(f"{name} = {val!r} s must be a positive finite number",
                                  field=name, value=val, unit="s", allowed="(0, inf) s")
    n = int(round(duration / step_s))
    if n < 1 or n > 10_000_000:
        raise ValidationError(f"duration / step_s = {duration / step_s:g} samples is out of range",
                              field="step_s", value=step_s, unit="s",
                              allowed="1 to 1e7 steps per duration")
    return np.arange(n + 1) * float(step_s)


def _shape_args(time, amplitude, duration, start):
    t, dt = _time(time)
    for name, val, lo, unit in (("amplitude", amplitude, -math.inf, ""),
                                ("duration", duration, 0.0, "s"), ("start", start, -math.inf,
                                                                    "s")):
        if isinstance(val, bool) or not isinstance(val, (int, float, np.floating)) \
                or not math.isfinite(val) or val < lo:
            allowed = "finite" if lo == -math.inf else "[0, inf) s"
            raise ValidationError(f"{name} = {val!r} {unit} is out of range: allowed {allowed}",
                                  field=name, value=val, unit=unit, allowed=allowed)
    return t, dt


def _on(t, dt, t0, t1):
    tol = 1e-9 * dt
    return (t >= t0 - tol) & (t < t1 - tol)


def step(time, amplitude, *, start=0.0) -> np.ndarray:
    """A step input sampled on ``time``: ``amplitude`` from ``start`` on, 0 before.

    Parameters
    ----------
    time : array_like, shape (N,)
        Uniform sample times. [s]
    amplitude : float
        Step height. [input unit, e.g. N m]
    start : float
        Switch-on time; exact when on a sample, else it takes effect at the next sample. [s]

    Returns
    -------
    ndarray, shape (N,)
    """
    t, dt = _shape_args(time, amplitude, 0.0, start)
    return np.where(_on(t, dt, start, math.inf), float(amplitude), 0.0)


def pulse(time, amplitude, duration, *, start=0.0) -> np.ndarray:
    """A rectangular pulse: ``amplitude`` on [start, start + duration), 0 elsewhere.

    Parameters
    ----------
    time : array_like, shape (N,)
        Uniform sample times. [s]
    amplitude : float
        Pulse height. [input unit, e.g. N m]
    duration : float
        Pulse length. [s]
    start : float
        Switch-on time (switch times off the sample grid take effect at the next sample). [s]

    Returns
    -------
    ndarray, shape (N,)
    """
    t, dt = _shape_args(time, amplitude, duration, start)
    return np.where(_on(t, dt, start, start + duration), float(amplitude), 0.0)


def doublet(time, amplitude, duration, *, start=0.0) -> np.ndarray:
    """A doublet: +amplitude for ``duration``, then -amplitude for ``duration``.

    Parameters
    ----------
    time : array_like, shape (N,)
        Uniform sample times. [s]
    amplitude : float
        Height of each half. [input unit, e.g. N m]
    duration : float
        Length of each half. [s]
    start : float
        Switch-on time. [s]

    Returns
    -------
    ndarray, shape (N,)
    """
    t, dt = _shape_args(time, amplitude, duration, start)
    first = _on(t, dt, start, start + duration)
    second = _on(t, dt, start + duration, start + 2 * duration)
    return np.where(first, float(amplitude), 0.0) - np.where(second, float(amplitude), 0.0)
