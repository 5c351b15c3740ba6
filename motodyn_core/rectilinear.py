"""Rectilinear motion: the one entry point to both acceleration models (thesis 1.2-1.8).

Two variants, never mixed (docs/model/rectilinear.md):

``"published"`` -- :func:`simulate_published` (:mod:`motodyn_core.acceleration_published`), the
    Simulink model rectilinear_motion.mdl as printed, on the thesis's Table 5 machine.
``"corrected"`` -- :func:`simulate_corrected` and :func:`simulate_corrected_batch`
    (:mod:`motodyn_core.acceleration_corrected`), the launch model with clutch, limits, rev
    limiter and shifts, on the consistent machine.

Options, results, figures and loads are in :mod:`motodyn_core.acceleration`; engine power, ratios
and thrust in :mod:`motodyn_core.driveline`. This module re-exports them under their old names.
"""

from __future__ import annotations

from .acceleration import (LIMITS, VARIANTS, AccelerationOptions, AccelerationRun, Metrics, check_variant,
                           compute_metrics, traction_threshold, wheelie_threshold)
from .acceleration_corrected import simulate_corrected, simulate_corrected_batch
from .acceleration_published import simulate_published
from .driveline import engine_power
from .errors import ValidationError
from .setup import Setup

__all__ = ["AccelerationOptions", "AccelerationRun", "Metrics", "LIMITS", "VARIANTS",
           "engine_power", "simulate_published", "simulate_corrected",
           "simulate_corrected_batch", "simulate", "compute_metrics", "traction_threshold",
           "wheelie_threshold"]


def simulate(setup: Setup, variant: str, *, gear: int | None = None,
             options: AccelerationOptions | None = None) -> AccelerationRun:
    """Run either variant; ``variant`` is checked so the two cannot be mixed silently.

    Parameters
    ----------
    setup : Setup
    variant : str
        ``"published"`` or ``"corrected"``.
    gear : int, optional
        Published: the one gear (default 1). Corrected: the start gear; given with ``options``
        it must equal ``options.start_gear`` (or the run would silently ignore one of them). [-]
    options : AccelerationOptions, optional
        Corrected: the model's options. Published: only its duration and time step are used.

    Returns
    -------
    AccelerationRun

    Raises
    ------
    ValidationError
        For an unknown variant, or a ``gear`` that contradicts ``options.start_gear``.
    """
    check_variant(variant)
    if gear is not None and options is not None and variant == "corrected" and gear != options.start_gear:
        raise ValidationError(f"gear = {gear!r} contradicts options.start_gear = {options.start_gear!r}; "
                              "give one of them", field="gear", value=gear,
                              allowed=f"{options.start_gear} (options.start_gear)")
    if variant == "published":
        o = options or AccelerationOptions()
        return simulate_published(setup, 1 if gear is None else gear, duration=o.duration,
                                  time_step=o.time_step)
    if options is None:
        options = AccelerationOptions() if gear is None else AccelerationOptions(start_gear=gear)
    return simulate_corrected(setup, options)
