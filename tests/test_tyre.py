"""Tyre calculator (thesis 1.1, tire.m)."""

import numpy as np
import pytest
from hypothesis import given
import hypothesis.strategies as hst

from motodyn_core import ValidationError, parse_tyre_code, tyre_size


def test_figure_4_tire_m_output():
    # Thesis Figure 4: [180 55 17] -> 99.0, 431.8, 629.8, 314.9 mm.
    t = parse_tyre_code("180/55-17").as_mm()
    assert t["width_mm"] == 180.0
    assert t["height_mm"] == pytest.approx(99.0, abs=1e-9)
    assert t["rim_mm"] == pytest.approx(431.8, abs=1e-9)
    assert t["diameter_mm"] == pytest.approx(629.8, abs=1e-9)
    assert t["radius_mm"] == pytest.approx(314.9, abs=1e-9)
    assert t["section_radius_mm"] == pytest.approx(90.0)


def test_thesis_130_90_16_example():
    # Thesis 1.1: 130/90-16 -> height 117, rim 406.4, diameter 640.4, radius 320.2 mm.
    t = parse_tyre_code("130/90-16")
    assert t.height == pytest.approx(0.117)
    assert t.rim == pytest.approx(0.4064)
    assert t.diameter == pytest.approx(0.6404)
    assert t.radius == pytest.approx(0.3202)


@pytest.mark.parametrize("code", ["180/55-17", "180/55 ZR17", "180/55R17", "180/55 ZR 17 73W",
                                  "180/55-17 73W", "180 55 17", "[180 55 17]", "180/55zr17",
                                  " 180 / 55 - 17 ", "180/55 ZR17 (73W)"])
def test_code_forms_agree(code):
    assert parse_tyre_code(code).radius == pytest.approx(0.3149)


def test_front_tyre_with_load_index():
    t = parse_tyre_code("120/70 ZR 17 58W")
    assert t.width == pytest.approx(0.120)
    assert t.height == pytest.approx(0.084)
    assert t.radius == pytest.approx((431.8 + 168) / 2000)


@pytest.mark.parametrize("code, words", [
    ("", "empty"), ("abc", "not a size code"), ("180/55", "not a size code"),
    ("0/55-17", "tyre width = 0 mm"), ("180/-5-17", "not a size code"),
    ("180/55-0", "rim diameter = 0 inch"), ("9999/55-17", "tyre width = 9999 mm"),
    ("180/500-17", "aspect ratio = 500"), ("180/55-99", "rim diameter = 99"),
])
def test_garbage_codes_get_clear_errors(code, words):
    with pytest.raises(ValidationError, match=words):
        parse_tyre_code(code)


def test_non_text_code_rejected():
    with pytest.raises(ValidationError, match="must be text"):
        parse_tyre_code(180)


def test_vectorized_over_arrays():
    t = tyre_size(np.array([120, 180]), 55, np.array([[16], [17]]))
    assert t.radius.shape == (2, 2)
    assert t.radius[1, 1] == pytest.approx(0.3149)
    assert isinstance(tyre_size(180, 55, 17).radius, float)


def test_nan_in_array_rejected():
    with pytest.raises(ValidationError, match="tyre width"):
        tyre_size([180, np.nan], 55, 17)


@given(hst.integers(50, 399), hst.integers(20, 119), hst.integers(8, 23))
def test_code_and_numbers_agree_and_sizes_order(w, a, d):
    """Replaces the tire.m formulas restated line by line: the parsed code and the numeric entry
    point give the same tyre (a parser that swapped or misread a field fails), and every
    dimension grows with the number that should grow it and with nothing else."""
    t = parse_tyre_code(f"{w}/{a}-{d}")
    n = tyre_size(w, a, d)
    assert (t.width, t.height, t.rim, t.diameter, t.radius, t.section_radius) == \
        pytest.approx((n.width, n.height, n.rim, n.diameter, n.radius, n.section_radius), rel=1e-15)
    wider, taller, bigger = tyre_size(w + 1, a, d), tyre_size(w, a + 1, d), tyre_size(w, a, d + 1)
    assert wider.radius > n.radius and taller.radius > n.radius and bigger.radius > n.radius
    assert bigger.height == n.height and taller.rim == wider.rim == n.rim
    assert wider.section_radius > n.section_radius == taller.section_radius == bigger.section_radius
    # One rim inch adds 12.7 mm of radius (1 inch = 25.4 mm, ISO 4000-1); sidewalls do not change.
    assert bigger.radius - n.radius == pytest.approx(0.0127, abs=1e-12)
