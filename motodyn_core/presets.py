"""Preset setups, as data.

``DUCATI_848`` is the thesis's machine: Table 1 (power curve), Table 5 and
Figure 12 (rectilinear inputs and transmission) and Table 9 with the listing of
steadyturning.m (the bodies). Tyre codes are the 848's stock sizes; their radii are the
corrected models' wheel radii. The chapter values that only the as-published models use
(Table 5's mass, centre of gravity and rolling radius, Table 9's wheel radius) are in
``"published"`` (docs/MODEL.md 7.1). Values the
thesis does not give are marked ``# motodyn default`` with the reason.
"""

from __future__ import annotations

import math

from .setup import CV, RPM, Setup

__all__ = ["DUCATI_848", "ducati_848", "PRESETS"]

DUCATI_848 = {
    "version": 2,
    "name": "Ducati 848 (thesis)",
    "vehicle": {                       # Table 5 and 9
        "wheelbase": 1.414,
        "drag_area": 0.35,
        "air_density": 1.167,
        "rolling_coefficient": 0.02,   # 1.2.1
        "gravity": 9.8,                # the thesis's g
    },
    "published": {                     # the thesis's chapter values, as-published models only
        "mass": 260.0,                 # Table 5
        "cg_height": 0.461,            # Table 5
        "cg_from_rear": 0.480,         # Table 5; b from the rear contact (MODEL.md 2)
        "rear_rolling_radius": 0.316,  # Table 5
        "front_wheel_radius": 0.305,   # Table 9
    },
    "engine": {                        # Table 1: 10+0.008 rpm, -40+0.018 rpm, 340-0.02 rpm [CV]
        "speeds": [0.0, 5000 * RPM, 10000 * RPM, 11000 * RPM],
        "powers": [10 * CV, 50 * CV, 140 * CV, 120 * CV],
        "rev_limit": 11000 * RPM,      # motodyn default: Table 1 ends at 11000 rpm
    },
    "transmission": {                  # Figure 12
        "gears": [[37, 15], [30, 17], [28, 20], [26, 22], [24, 23], [23, 24]],
        "primary_ratio": 1.84,
        "front_sprocket": 15,
        "rear_sprocket": 39,
        "efficiency": 0.92,            # motodyn default: chain and gearbox losses of about 8 %
    },
    "tyres": {"front": "120/70 ZR17", "rear": "180/55 ZR17"},
    "chassis": {                       # Table 9 and steadyturning.m (Sharp 1971's standard machine)
        "trail": 0.116,
        "caster": math.radians(27.0),
        "steering_lock": math.radians(30.0),   # motodyn default: a sports bike's lock
        "front_mass": 30.7,
        "front_cg_offset": 0.024,
        "front_cg_height": 0.461,      # the listing's 0.0461 is a typo (MODEL.md 4)
        "front_roll_inertia": 1.23,
        "front_yaw_inertia": 0.44,
        "steering_damping": 6.8,
        "front_wheel_inertia": 0.72,
        "front_cornering_stiffness": 11200.0,
        "front_camber_stiffness": 940.0,
        "front_relaxation_length": 0.244,  # Sharp 1971, 0.8 ft (the thesis has none)
        "rear_mass": 217.5,
        "rear_cg_from_rear": 0.480,
        "rear_cg_height": 0.616,
        "rear_roll_inertia": 31.20,
        "rear_yaw_inertia": 21.08,
        "rear_product_inertia": 1.74,
        "rear_wheel_inertia": 1.05,
        "rear_cornering_stiffness": 15800.0,
        "rear_camber_stiffness": 1320.0,
        "rear_relaxation_length": 0.244,   # Sharp 1971, 0.8 ft
    },
}

PRESETS = {"ducati_848": DUCATI_848}


def ducati_848() -> Setup:
    """The thesis's Ducati 848 as a validated :class:`~motodyn_core.setup.Setup`."""
    return Setup.from_dict(DUCATI_848)
