"""Figure builders called directly, and numerical robustness over the sliders' ranges (issues 5, 6)."""

import dataclasses
import math

import numpy as np
import plotly.graph_objects as go
import pytest
from hypothesis import given, settings
import hypothesis.strategies as hst

from motodyn_core import ducati_848, parse_tyre_code
from motodyn_core.gearing import gearing_table, sprocket_grid, thrust_curves
from motodyn_core.rectilinear import AccelerationOptions, simulate_corrected, simulate_published
from motodyn_core.tables import acceleration_columns, to_csv, turning_columns
from motodyn_core.turning import turn_corrected, turn_published
from motodyn_ui import figures

S = ducati_848()


def as_figure(build, *args) -> go.Figure:
    """A builder's figure dict as go.Figure, which checks every property against Plotly's schema."""
    return go.Figure(build(*args))


def ys(fig: go.Figure, with_gaps: bool = True):
    """(name, y) of every trace; ``with_gaps=False`` leaves out the per-limit segments, which have gaps."""
    for tr in fig.data:
        if getattr(tr, "y", None) is not None:
            if not with_gaps and str(tr.legendgroup).startswith("limit-"):
                continue
            yield tr.name, np.asarray(tr.y, dtype=float)


@settings(max_examples=80, deadline=None)
@given(hst.lists(hst.floats(-1e6, 1e6, allow_nan=False), min_size=1, max_size=5000), hst.integers(4, 800))
def test_decimate_keeps_extremes_and_order(values, n):
    y = np.asarray(values)
    x = np.arange(y.size) * 0.01
    xd, yd = figures.decimate(x, y, n)
    assert yd.max() == y.max() and yd.min() == y.min()
    assert xd[0] == x[0] and xd[-1] == x[-1]
    assert np.all(np.diff(xd) > 0) and xd.size <= max(n + 2, y.size if y.size <= n else 0)
    assert set(np.round(xd, 6)) <= set(np.round(x, 6))


def test_acceleration_figure_layout_and_overlay():
    runs = {"A": simulate_corrected(S), "B": simulate_published(S, 4)}
    fig = as_figure(figures.acceleration_figure, runs)
    assert len(fig.layout.annotations) >= 6
    b = [tr for tr in fig.data if tr.legendgroup == "B"]
    assert len(b) == 6 and all(tr.line.dash == "dash" for tr in b)
    assert sum(tr.showlegend for tr in b) == 1
    # The published run's front load goes below -300 N only in the first instants: the axis stays readable.
    assert fig.layout.yaxis5.range[0] >= -400
    # Each column's two panels share one time axis, labelled once under the bottom panel.
    assert [fig.layout[f"xaxis{i or ''}"].matches for i in (0, 2, 3)] == ["x4", "x5", "x6"]
    assert fig.layout.xaxis2.showticklabels is False and fig.layout.xaxis5.title.text == "time (s)"
    assert {a.font.size for a in fig.layout.annotations} == {12}    # the long load titles fit their panels


def test_tyre_section_is_to_scale():
    fig = as_figure(figures.tyre_section_figure, parse_tyre_code("180/55-17"), "180/55-17")
    tr = fig.data[0]
    assert max(tr.y) == pytest.approx(99.0, abs=0.01)     # the crown at the sidewall height
    assert max(tr.x) - min(tr.x) == pytest.approx(180.0, abs=0.05)   # widest at the equator: W
    rim = fig.layout.shapes[0]
    assert rim.x1 - rim.x0 == pytest.approx(2 * math.sqrt(90 ** 2 - 9 ** 2))   # where the torus meets the rim
    assert fig.layout.yaxis.scaleanchor == "x"


def test_gearing_figures():
    t = gearing_table(S)
    c = thrust_curves(S, np.linspace(1, 90, 100))
    f = as_figure(figures.gearing_figure, {"A": t}, {"A": c}, 11000)
    speed = [tr for tr in f.data if tr.xaxis == "x"]
    thrust = [tr for tr in f.data if tr.xaxis == "x2"]
    assert len(speed) == 6 and max(speed[5].y) == pytest.approx(t.speed_at_rev_limit[5] * 3.6)
    assert max(speed[5].x) == 11000
    assert np.nanmax(thrust[0].y) == pytest.approx(np.max(c.thrust[0][c.in_range[0]]))
    assert any("wheelie" in tr.name for tr in thrust) and any("traction" in tr.name for tr in thrust)
    assert len(f.layout.shapes) == len(c.shift_speed) and all(sh.xref == "x2" for sh in f.layout.shapes)
    # The legend lists the thrust panel; every gear line of a setup, in either panel, toggles with it.
    assert not any(tr.showlegend for tr in speed) and {tr.legendgroup for tr in f.data if "gear" in tr.name} == {"A"}
    g = sprocket_grid(S, np.array([14, 15]), np.array([38, 39, 40]))
    h = as_figure(figures.heatmap_figure, g, "time_0_200")
    assert np.allclose(h.data[0].z, g["time_0_200"])


def test_heatmap_labels_unreached_cells():
    g = sprocket_grid(S, np.array([15]), np.array([39]), AccelerationOptions(duration=3.0))
    h = as_figure(figures.heatmap_figure, g, "time_0_200")
    assert h.data[0].text[0][0] == "not reached"


@settings(max_examples=30, deadline=None)
@given(front=hst.integers(12, 18), rear=hst.integers(34, 50), primary=hst.floats(1.5, 2.2),
       mass=hst.floats(150, 400), cda=hst.floats(0.15, 0.8), cgh=hst.floats(0.3, 0.8), cgb=hst.floats(0.4, 1.0),
       gear=hst.integers(1, 6), variant=hst.sampled_from(["corrected", "published"]),
       launch=hst.integers(3000, 10500), mu=hst.floats(0.3, 1.6), shift_time=hst.floats(0, 0.5),
       flags=hst.lists(hst.booleans(), min_size=7, max_size=7))
def test_acceleration_sliders_never_plot_nan(front, rear, primary, mass, cda, cgh, cgb, gear, variant, launch, mu,
                                             shift_time, flags):
    s = dataclasses.replace(
        S, vehicle=dataclasses.replace(S.vehicle, drag_area=cda),
        published=dataclasses.replace(S.published, mass=mass, cg_height=cgh, cg_from_rear=cgb),
        chassis=dataclasses.replace(S.chassis, rear_mass=mass, rear_cg_height=cgh, rear_cg_from_rear=cgb),
        transmission=dataclasses.replace(S.transmission, front_sprocket=front, rear_sprocket=rear,
                                         primary_ratio=primary))
    opts = AccelerationOptions(clutch_launch=flags[0], launch_speed=launch * 2 * math.pi / 60, shifting=flags[1],
                               traction_limit=flags[2], friction_coefficient=mu, wheelie_limit=flags[3],
                               rev_limiter=flags[4], driveline_losses=flags[5], consistent_loads=flags[6],
                               shift_time=shift_time, start_gear=gear)
    run = simulate_published(s, gear) if variant == "published" else simulate_corrected(s, opts)
    fig = as_figure(figures.acceleration_figure, {"A": run})
    for name, y in ys(fig):
        assert not np.any(np.isinf(y)), name
    for name, y in ys(fig, with_gaps=False):
        assert np.all(np.isfinite(y)), name
    # Every limit that governs a plotted instant has its coloured segment.
    groups = {tr.legendgroup for tr in fig.data}
    shown = run.limit[figures.decimate_index(run.acceleration, 2 * figures.MAX_POINTS)]
    assert {f"limit-{lim}" for lim in set(shown)} <= groups
    csv = to_csv(acceleration_columns(run))
    assert "nan" not in csv and "inf" not in csv


@settings(max_examples=40, deadline=None)
@given(roll=hst.floats(5, 75), lo=hst.floats(0.5, 29.0), width=hst.floats(0.1, 29.5), caster=hst.floats(18, 35),
       trail=hst.floats(0.05, 0.15), cgh=hst.floats(0.4, 0.9), variant=hst.sampled_from(["corrected", "published"]))
def test_cornering_sliders_plot_numbers_or_gaps_with_reasons(roll, lo, width, caster, trail, cgh, variant):
    s = dataclasses.replace(S, chassis=dataclasses.replace(S.chassis, caster=math.radians(caster), trail=trail,
                                                             rear_cg_height=cgh))
    steer = np.radians(np.linspace(lo, min(lo + width, 30.0), 120))
    model = turn_corrected if variant == "corrected" else turn_published
    res = model(s, np.array([math.radians(roll)])[:, None], steer[None, :])
    valid = np.ravel(res.valid)
    for build in (figures.turn_figure, figures.tyre_forces_figure, figures.thrust_steer_figure):
        fig = as_figure(build, {"A": res})
        for name, y in ys(fig):
            assert np.all(np.isfinite(y[valid])), name
            assert np.all(np.isnan(y[~valid])), name
    reasons = np.ravel(res.reason)
    assert np.all((reasons == "") == valid)
    a = to_csv(turning_columns(res))
    assert a == to_csv(turning_columns(model(s, np.array([math.radians(roll)])[:, None], steer[None, :])))
    assert "nan" not in a.replace("variant", "")


def test_figure_json_is_deterministic():
    a = as_figure(figures.acceleration_figure, {"A": simulate_corrected(S)}).to_json()
    b = as_figure(figures.acceleration_figure, {"A": simulate_corrected(S)}).to_json()
    assert a == b
    r = turn_corrected(S, np.radians([[20], [30]]), np.radians([1.0, 2.0, 3.0]))
    f = as_figure(figures.roll_family_figure, r)
    assert len(f.data) == 2 and np.allclose(f.data[1].y, r.torque[1])


def _every_figure():
    """(name, figure dict) of every builder, on the preset's results."""
    from motodyn_core.turning import combined_cg_offset, roll_angle

    run, res = simulate_corrected(S), turn_corrected(S, np.radians([[30.0]]), np.radians(np.linspace(1, 12, 40)))
    fam = turn_corrected(S, np.radians([[20.0], [40.0]]), np.radians(np.linspace(1, 12, 40)))
    ideal = np.radians(np.linspace(0, 55, 12))
    yield "tyre_section", figures.tyre_section_figure(parse_tyre_code("180/55-17"), "180/55-17")
    yield "acceleration", figures.acceleration_figure({"A": run, "B": simulate_published(S, 4)})
    yield "two_gears", figures.two_gears_figure({"gear 1": run, "B: gear 2": simulate_corrected(S, AccelerationOptions(
        shifting=False, start_gear=2))})
    yield "gearing", figures.gearing_figure({"A": gearing_table(S)}, {"A": thrust_curves(S, np.linspace(1, 90, 50))},
                                            11000)
    yield "heatmap", figures.heatmap_figure(sprocket_grid(S, np.array([14, 15]), np.array([38, 39])), "top_speed")
    for build in (figures.turn_figure, figures.tyre_forces_figure, figures.thrust_steer_figure):
        yield build.__name__, build({"A": res})
    yield "roll_family", figures.roll_family_figure(fam, "speed", "speed (m/s)")
    yield "roll_angle", figures.roll_angle_figure(np.degrees(ideal), {"180 mm": roll_angle(ideal, cg_height=0.5,
                                                                                          section_radius=0.09)})
    yield "riding_style", figures.riding_style_figure({"A upright": 0.7, "D hanging off": roll_angle(
        0.7, cg_height=0.5, section_radius=0.09, cg_offset=combined_cg_offset(160.0, 75.0, 0.2))})
    yield "errata_torque", figures.errata_torque_figure(np.linspace(1, 12, 40), res.torque[0], res.torque[0] * 2, 30)


@pytest.mark.parametrize("name, fig", list(_every_figure()), ids=lambda v: v if isinstance(v, str) else "")
def test_every_figure_is_valid_plotly_and_sent_as_json(name, fig):
    import json

    from motodyn_ui import plot

    checked = go.Figure(fig)          # raises on any property Plotly does not know
    assert checked.data and fig["layout"]["template"]["layout"]
    assert {tr.get("type", "scatter") for tr in fig["data"]} == set(fig["layout"]["template"]["data"])
    sent = json.loads(plot.spec(fig))            # strict JSON: NaN and inf go as null
    assert sent["config"]["displaylogo"] is False and len(sent["data"]) == len(fig["data"])
    first = np.asarray(fig["data"][0].get("y", fig["data"][0].get("z")), dtype=float)
    assert np.allclose(np.asarray(sent["data"][0].get("y", sent["data"][0].get("z")), dtype=float), first,
                       equal_nan=True)
