"""Equality for result dataclasses that hold numpy arrays.

A dataclass's generated ``==`` compares its fields as a tuple, and for arrays that raises ("the
truth value of an array ... is ambiguous"). Results compare equal when every field has the same
shape, kind and values, NaN (a masked point) equal to NaN; they are unhashable, like the arrays.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["array_equality"]


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
            return False
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, (tuple, list)) and isinstance(b, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return bool(a == b)


def array_equality(cls):
    """Class decorator for a dataclass: ``==`` compares array fields element by element.

    Parameters
    ----------
    cls : type
        A dataclass (apply this decorator above ``@dataclass``).
    """
    def __eq__(self, other):
        if other.__class__ is not self.__class__:
            return NotImplemented
        return all(_same(getattr(self, f.name), getattr(other, f.name)) for f in dataclasses.fields(self))

    cls.__eq__ = __eq__
    cls.__hash__ = None
    return cls
