"""Tyre size calculator (thesis 1.1, tire.m).

A size code ``W/A-D`` gives the section width W [mm], the sidewall height as A %
of W, and the rim diameter D [inch]. The thesis's tire.m computes::

    high = A/100 * W;  rim = 25.4 * D;  diameter = rim + 2 * high;  radius = diameter / 2

For cornering the tyre is a torus whose cross-section radius is t = W/2
(thesis 2.3.1; MODEL.md section 1).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .errors import ValidationError

__all__ = ["TyreSize", "tyre_size", "parse_tyre_code", "INCH"]

#: One inch in m.
INCH = 0.0254

# Limits wide enough for every road tyre from scooters to trucks' singles.
_WIDTH_MM = (50.0, 400.0)
_ASPECT = (20.0, 120.0)
_RIM_IN = (8.0, 24.0)

_CODE = re.compile(
    r"""^\s*
    (?P<w>\d+(?:\.\d+)?)\s*/\s*(?P<a>\d+(?:\.\d+)?)      # width / aspect
    \s*(?:-\s*|[A-Z]{0,2}R\s*|B\s*|\s)\s*                  # '-', 'R', 'ZR', 'VR', 'B' or a space
    (?:-\s*)?(?P<d>\d+(?:\.\d+)?)                          # rim
    (?:\s*\(?\s*\d{2,3}\s*[A-Z]\s*\)?)?                    # load index and speed rating, e.g. 58W
    (?:\s*(?:TL|TT))?\s*$""",
    re.VERBOSE | re.IGNORECASE)

_THREE_NUMBERS = re.compile(r"^\s*\[?\s*(\d+(?:\.\d+)?)[\s,]+(\d+(?:\.\d+)?)[\s,]+(\d+(?:\.\d+)?)\s*\]?\s*$")


@dataclass(frozen=True)
class TyreSize:
    """Dimensions of a tyre; arrays when the inputs were arrays.

    Attributes
    ----------
    width : float or ndarray
        Section width W. [m]
    height : float or ndarray
        Sidewall height, aspect ratio times width. [m]
    rim : float or ndarray
        Rim diameter. [m]
    diameter : float or ndarray
        Overall diameter, rim + 2 height. [m]
    radius : float or ndarray
        Unloaded radius, half the diameter (tire.m's "radii"). [m]
    section_radius : float or ndarray
        Cross-section radius t = W/2 of the toroidal tyre used in cornering. [m]
    """

    width: float | np.ndarray
    height: float | np.ndarray
    rim: float | np.ndarray
    diameter: float | np.ndarray
    radius: float | np.ndarray
    section_radius: float | np.ndarray

    def as_mm(self) -> dict:
        """The dimensions in mm, the units of the size code, keyed ``*_mm``."""
        # Rounded to 1e-9 mm so that 17 inch prints as 431.8, not 431.79999999999995.
        mm = {f"{k}_mm": np.round(np.asarray(getattr(self, k)) * 1e3, 9)
              for k in ("width", "height", "rim", "diameter", "radius", "section_radius")}
        mm["radius_m"] = np.round(np.asarray(self.radius), 12)
        return {k: (float(v) if v.ndim == 0 else v) for k, v in mm.items()}


def _check_range(name: str, values: np.ndarray, lo: float, hi: float, unit: str) -> None:
    bad = ~np.isfinite(values) | (values < lo) | (values > hi)
    if np.any(bad):
        v = values[bad].flat[0] if values.ndim else float(values)
        raise ValidationError(f"{name} = {v:g} {unit} is out of range: allowed {lo:g} to {hi:g} {unit}",
                              field=name, value=float(v), unit=unit, allowed=f"{lo:g} to {hi:g} {unit}")


def tyre_size(width_mm, aspect_percent, rim_inch) -> TyreSize:
    """Dimensions from the three numbers of a size code (tire.m), vectorized.

    Parameters
    ----------
    width_mm : array_like
        Section width, the first number of the code. [mm]
    aspect_percent : array_like
        Sidewall height as a percentage of the width, the second number. [%]
    rim_inch : array_like
        Rim diameter, the third number. [inch]

    Returns
    -------
    TyreSize
        SI dimensions, broadcast over the inputs; floats for scalar inputs.

    Raises
    ------
    ValidationError
        If any number is not finite or outside the ranges of real tyres
        (width 50-400 mm, aspect 20-120 %, rim 8-24 inch).

    Examples
    --------
    >>> round(tyre_size(180, 55, 17).radius * 1000, 1)   # thesis Figure 4
    314.9
    """
    try:
        w, a, d = np.broadcast_arrays(np.asarray(width_mm, dtype=float),
                                      np.asarray(aspect_percent, dtype=float),
                                      np.asarray(rim_inch, dtype=float))
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"tyre numbers must be numbers of matching shapes: {exc}",
                              field="tyre") from None
    _check_range("tyre width", w, *_WIDTH_MM, "mm")
    _check_range("tyre aspect ratio", a, *_ASPECT, "%")
    _check_range("rim diameter", d, *_RIM_IN, "inch")
    width = w * 1e-3
    height = a / 100.0 * width
    rim = d * INCH
    diameter = rim + 2.0 * height
    out = [width, height, rim, diameter, diameter / 2.0, width / 2.0]
    if w.ndim == 0:
        out = [float(x) for x in out]
    return TyreSize(*out)


def parse_tyre_code(code: str) -> TyreSize:
    """Dimensions from a size code.

    Accepts the forms on tyre sidewalls and in the thesis: ``180/55-17``,
    ``180/55 ZR17``, ``180/55R17``, ``120/70 ZR 17 58W``, ``130/90-16 67H``, and the
    three numbers tire.m asks for, ``180 55 17`` or ``[180 55 17]``.

    Parameters
    ----------
    code : str
        The size code (width mm / aspect % - rim inch).

    Raises
    ------
    ValidationError
        For text that is not a size code, and for sizes no tyre has.
    """
    if not isinstance(code, str):
        raise ValidationError(f"tyre code must be text, got {type(code).__name__}",
                              field="tyre code", value=code)
    text = code.strip()
    if not text:
        raise ValidationError("tyre code is empty: write it as width/aspect-rim, e.g. 180/55-17",
                              field="tyre code", value=code, allowed="W/A-D, e.g. 180/55-17")
    m = _CODE.match(text) or _THREE_NUMBERS.match(text)
    if m is None:
        raise ValidationError(
            f"tyre code {code!r} is not a size code: write width/aspect-rim, e.g. 180/55-17 "
            "or 180/55 ZR17", field="tyre code", value=code, allowed="W/A-D, e.g. 180/55-17")
    w, a, d = (float(x) for x in m.groups())
    return tyre_size(w, a, d)

