"""Non-SI units as their SI value: one place, one meaning each.

Every constant is *one unit expressed in SI*, so a value in that unit is multiplied by it on the
way in and divided by it on the way out: ``speed_ms = speed_kmh * KMH``,
``speed_kmh = speed_ms / KMH``. The core computes in SI only; these are for its edges (presets,
CLI, tables) and for tests that quote published figures.
"""

from __future__ import annotations

import math

__all__ = ["KMH", "MPH", "RPM", "CV", "HP", "DEG", "EIGHTH_MILE", "QUARTER_MILE"]

#: One km/h in m/s.
KMH = 1.0 / 3.6
#: One mile per hour in m/s (international mile, 1609.344 m).
MPH = 0.44704
#: One revolution per minute in rad/s.
RPM = 2.0 * math.pi / 60.0
#: One metric horsepower (CV, PS) in W, as the thesis uses it (Table 2).
CV = 735.5
#: One mechanical (imperial) horsepower in W, as US magazines quote wheel power.
HP = 745.699872
#: One degree in rad.
DEG = math.pi / 180.0
#: The drag strip's eighth and quarter mile. [m]
EIGHTH_MILE = 201.168
QUARTER_MILE = 402.336
