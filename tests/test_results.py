"""Result objects compare by value: equal runs are ==, different ones are not, and == never raises."""

import dataclasses

import numpy as np
import pytest

from motodyn_core import ducati_848, sharp
from motodyn_core.braking import brake
from motodyn_core.gearing import gearing_table, sprocket_change, thrust_curves
from motodyn_core.laptime import lap
from motodyn_core.rectilinear import simulate_corrected, simulate_published
from motodyn_core.tracks import load_track
from motodyn_core.turning import turn_corrected, turn_published

S = ducati_848()
HEAVY = dataclasses.replace(S, chassis=dataclasses.replace(S.chassis, rear_mass=260.0),
                            published=dataclasses.replace(S.published, mass=300.0))

MAKERS = {
    "acceleration": lambda s: simulate_corrected(s),
    "published acceleration": lambda s: simulate_published(s, 4),
    "turning (with masked points)": lambda s: turn_corrected(s, np.radians([30.0, 95.0])[:, None],
                                                             np.radians([1.0, 5.0])),
    "published turning": lambda s: turn_published(s, 0.5, [0.05, 0.1]),
    "gearing table": lambda s: gearing_table(s),
    "thrust curves": lambda s: thrust_curves(s, [10.0, 20.0]),
    "lap": lambda s: lap(s, load_track("brands-hatch", step=2.0)),
    "braking": lambda s: brake(s, 30.0),
    "modes": lambda s: sharp.modes(sharp.from_setup(s), [5.0, 10.0]),
}


@pytest.mark.parametrize("make", MAKERS.values(), ids=MAKERS)
def test_equal_results_compare_equal_and_different_ones_do_not(make):
    a, b = make(S), make(S)
    assert a is not b and a == b and not (a != b)
    assert make(HEAVY) != a
    with pytest.raises(TypeError):
        hash(a)


def test_sprocket_change_and_track_compare_by_value():
    assert sprocket_change(S, [1, 2]) == sprocket_change(S, [1, 2])
    assert sprocket_change(S, [1, 2]) != sprocket_change(S, [1, 3])
    assert load_track("sepang", step=2.0) == load_track("sepang", step=2.0)
    assert load_track("sepang", step=2.0) != load_track("sepang", line="race", step=2.0)
