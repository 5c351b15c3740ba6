"""Figure builders of the Stability page: valid Plotly figures that carry the core's numbers."""

import math

import hypothesis.strategies as hst
import numpy as np
import plotly.graph_objects as go
import pytest
from hypothesis import given, settings

from motodyn_core import ducati_848, sharp, whipple
from motodyn_core import stability as stab
from motodyn_core.tables import mode_shape_columns, stability_record
from motodyn_ui import figures_stability as fs

BIKE = whipple.BENCHMARK
V = np.linspace(0.0, 10.0, 101)


def bike_record():
    c = whipple.critical_speeds(BIKE, 10.0)
    return stability_record(whipple.modes(BIKE, V), {"weave": c.weave, "capsize": c.capsize, "wobble": None})


def test_locus_of_the_bicycle():
    modes = whipple.modes(BIKE, V)
    fig = fs.locus_figure({"bike": modes}, {"bike": bike_record()})
    go.Figure(fig)                                      # every property checked against Plotly's schema
    weave = [t for t in fig["data"] if t["name"] == "bike: weave"]
    real, freq, plane, speeds = weave                   # real part, frequency, complex plane, speed markers
    track = modes.mode("weave", real_pair=True)
    assert np.allclose(real["y"], track.real)
    # Table 2 at 5 m/s: -0.77534188219585 +- 4.46486771378823 i
    assert real["y"][50] == pytest.approx(-0.77534188219585, abs=1e-10)
    assert freq["y"][50] == pytest.approx(4.46486771378823 / (2 * math.pi), abs=1e-10)
    assert np.isnan(freq["y"][:6]).all() and np.isfinite(freq["y"][7:]).all()   # a real pair below v_d
    assert plane["y"][50] == pytest.approx(4.46486771378823) and plane["x"][50] == real["y"][50]
    every = fs.PLANE_EVERY
    assert np.allclose(speeds["marker"]["color"], V[::every] * 3.6)
    assert speeds["marker"]["coloraxis"] == "coloraxis" and np.allclose(speeds["x"], real["y"][::every])
    lines = [s["x0"] for s in fig["layout"]["shapes"] if s["type"] == "line" and s["xref"] == "x"]
    assert lines == pytest.approx([4.29238253634111 * 3.6, 6.02426201538837 * 3.6])
    stable = fig["layout"]["shapes"][0]
    assert stable["y1"] == 0 and stable["y0"] == fig["layout"]["yaxis"]["range"][0]


def test_locus_b_is_dashed_and_open():
    m = whipple.modes(BIKE, V)
    fig = fs.locus_figure({"A": m, "B": m})
    a, b = (next(t for t in fig["data"] if t["name"] == f"{x}: capsize" and t["mode"] == "markers") for x in "AB")
    assert a["marker"]["symbol"] == "square" and b["marker"]["symbol"] == "square-open"
    la, lb = (next(t for t in fig["data"] if t["name"] == f"{x}: capsize") for x in "AB")
    assert la["line"]["dash"] is None and lb["line"]["dash"] == "dash"


def test_locus_of_the_motorcycle_leaves_fast_roots_below_the_view():
    modes = sharp.modes(sharp.from_setup(ducati_848()), np.linspace(1.0, 80.0, 50))
    fig = fs.locus_figure({"A": modes})
    go.Figure(fig)
    lo, hi = fig["layout"]["yaxis"]["range"]
    assert lo >= fs.REAL_FLOOR * 1.2 and hi > 0
    other = next(t for t in fig["data"] if t["name"].startswith("A: other"))
    assert min(other["y"]) < lo                         # the tyre-lag roots exist, off the default view
    assert {"A: wobble", "A: weave", "A: capsize"} <= {t["name"] for t in fig["data"]}


def test_shape_figure_arrows():
    p = sharp.from_setup(ducati_848())
    m = sharp.modes(p, [30.0])
    shapes = {n: stab.mode_shape(m, n, reference=r) for n, r in (("weave", "roll"), ("wobble", "steer"))}
    fig = fs.shape_figure({"A": shapes}, {"A": 1.414}, 108.0)
    go.Figure(fig)
    for j, name in enumerate(shapes, 1):
        arrows = [t for t in fig["data"] if t["subplot"] == ("polar" if j == 1 else f"polar{j}")]
        r = np.array([t["r"][1] for t in arrows])
        mag = shapes[name].magnitude[0] / np.array([1, 1, 1, 1.414])
        assert r.max() == pytest.approx(1.0) and np.allclose(r, mag / mag.max())
        assert [t["theta"][1] for t in arrows] == pytest.approx(np.degrees(shapes[name].phase[0]))
    weave = next(t for t in fig["data"] if t["name"] == "roll")
    assert weave["theta"][1] == 0.0                     # the reference has phase 0
    assert "Hz" in fig["layout"]["annotations"][0]["text"]


def test_shape_columns():
    m = whipple.modes(BIKE, [5.0])
    cols = mode_shape_columns({"weave": whipple.mode_shape(BIKE, m, "weave")})
    assert list(cols["coordinate"]) == ["roll", "steer", "yaw", "lateral"]
    assert cols["magnitude"][0] == pytest.approx(1.0) and cols["phase_deg"][0] == 0.0
    assert cols["imag_rads"][0] == pytest.approx(4.46486771378823, abs=1e-10)


def _moto_response(torque, duration=0.2, speed=60 / 3.6):
    t = stab.time_grid(5.0, 0.01)
    return sharp.steer_torque_response(sharp.from_setup(ducati_848()), speed, stab.pulse(t, torque, duration), t)


def test_response_figure():
    res = _moto_response(10.0)
    fig = fs.response_figure({"A": res, "B": res}, 0.2)
    go.Figure(fig)
    roll = [t for t in fig["data"] if t["yaxis"] == "y"]
    assert [t["line"]["dash"] for t in roll] == [None, "dash"]
    assert max(roll[0]["y"]) == pytest.approx(np.degrees(res.roll).max())
    assert len(roll[0]["x"]) <= 202
    assert [s["x1"] for s in fig["layout"]["shapes"]] == [0.2, 0.2, 0.2]


@settings(max_examples=15, deadline=None)
@given(hst.floats(0.5, 40.0))
def test_words_mirror_with_the_torque(torque):
    """The model is linear and symmetric: the opposite torque gives the mirror-image story."""
    right, left = fs.countersteering_words(_moto_response(torque), torque, 0.2), \
        fs.countersteering_words(_moto_response(-torque), -torque, 0.2)
    swap = right.replace("right", "\0").replace("left", "right").replace("\0", "left")
    assert left == swap and "That is **countersteering**" in right


def test_words_without_torque():
    assert "runs straight" in fs.countersteering_words(_moto_response(0.0), 0.0, 0.2)


def test_narrow_variants_stack_the_panels():
    """Below NARROW px the locus's three panels and the three mode shapes are laid out one per row."""
    fig = fs.locus_figure({"bike": whipple.modes(BIKE, V)}, {"bike": bike_record()})
    patch = next(v["layout"] for v in fig["layout"]["meta"]["narrow"] if v["below"] == fs.NARROW)
    spans = sorted(patch[f"yaxis{i}"]["domain"] for i in ("", "2", "3"))
    assert all(a[1] < b[0] for a, b in zip(spans, spans[1:]))                    # no two panels overlap
    assert all(patch[f"xaxis{i}"]["domain"] == [0.0, 1.0] for i in ("", "2", "3"))
    m = whipple.modes(BIKE, [5.0])
    shapes = {n: whipple.mode_shape(BIKE, m, n) for n in ("weave", "capsize", "castering")}
    fig = fs.shape_figure({"bike": shapes}, {"bike": BIKE.w}, 18.0)
    patch = next(v["layout"] for v in fig["layout"]["meta"]["narrow"] if v["below"] == fs.NARROW)
    spans = sorted(patch[k]["domain"]["y"] for k in ("polar", "polar2", "polar3"))
    assert all(a[1] < b[0] for a, b in zip(spans, spans[1:]))
