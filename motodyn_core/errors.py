"""The one error class of motodyn_core."""

from __future__ import annotations

__all__ = ["ValidationError"]


class ValidationError(ValueError):
    """An input that the models cannot accept.

    Parameters
    ----------
    message : str
        The reason, written for a person.
    field : str, optional
        Dotted name of the offending input (``"vehicle.mass"``, ``"tyre code"``).
    value : object, optional
        The rejected value.
    unit : str, optional
        Unit of ``value`` as the core holds it (SI).
    allowed : str, optional
        The allowed range or form, in words.
    """

    def __init__(self, message: str, *, field: str | None = None, value: object = None,
                 unit: str | None = None, allowed: str | None = None) -> None:
        super().__init__(message)
        self.field = field
        self.value = value
        self.unit = unit
        self.allowed = allowed
