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
    assert len(b) == 5 and all(tr.line.dash == "dash" for tr in b)
    assert sum(tr.showlegend for tr in b) == 1
    # B's acceleration is coloured by its limits too, dashed, in groups of its own.
    b_limits = [tr for tr in fig.data if tr.legendgroup.startswith("B-limit-")]
    assert {tr.name for tr in b_limits} >= {"B: power"} and all(tr.line.dash == "dash" for tr in b_limits)
    assert {tr.line.color for tr in b_limits} <= set(figures.LIMIT_COLOURS.values())
    assert b[0].name == "B: Ducati 848 (thesis), as published"      # never "(thesis) (published)"
    # The published run's front load goes below -300 N only in the first instants: the axis stays readable.
    assert fig.layout.yaxis5.range[0] >= -400
    # Each column's two panels share one time axis, labelled once under the bottom panel.
    assert [fig.layout[f"xaxis{i or ''}"].matches for i in (0, 2, 3)] == ["x4", "x5", "x6"]
    assert fig.layout.xaxis2.showticklabels is False and fig.layout.xaxis5.title.text == "time (s)"
    assert {a.font.size for a in fig.layout.annotations} == {12}
    titles = [a.text for a in fig.layout.annotations]
    assert titles == ["speed (km/h)", "acceleration (m/s²)", "aerodynamic drag (N)", "engine force (N)",
                      "front wheel load (N)", "rear wheel load (N)"]
    # At 1440 px a panel is about 300 px wide: 12 px titles of up to 22 characters (~7 px each) fit it.
    assert max(map(len, titles)) <= 22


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
    # The legend lists the thrust panel; a gear's speed line toggles with its thrust line.
    assert not any(tr.showlegend for tr in speed)
    groups = [tr.legendgroup for tr in f.data if "gear" in tr.name]
    assert sorted(set(groups)) == [f"A gear {g}" for g in range(1, 7)] and all(groups.count(g) == 2 for g in groups)
    g = sprocket_grid(S, np.array([14, 15]), np.array([38, 39, 40]))
    h = as_figure(figures.heatmap_figure, g, "time_0_200")
    assert np.allclose(h.data[0].z, g["time_0_200"])
    assert h.data[1].x == tuple(r for _, r in figures.best_cells(g, "time_0_200"))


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
    # The axes hold every value of a corrected run (shift spikes included).
    if variant == "corrected":
        for i, (name, _, scale, _) in enumerate(figures.PANELS, 1):
            lo, hi = fig.layout[f"yaxis{i if i > 1 else ''}"].range
            y = getattr(run, name) * scale
            assert lo <= np.nanmin(y) and np.nanmax(y) <= hi, name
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
    assert len(a.splitlines()) == 1 + steer.size        # a header and one row per steering angle
    assert "nan" not in a.replace("variant", "")


def test_roll_family_traces_are_the_torque_rows():
    r = turn_corrected(S, np.radians([[20], [30]]), np.radians([1.0, 2.0, 3.0]))
    f = as_figure(figures.roll_family_figure, r)
    assert len(f.data) == 2
    assert np.allclose(f.data[0].y, r.torque[0]) and np.allclose(f.data[1].y, r.torque[1])
    assert not np.allclose(f.data[0].y, f.data[1].y)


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
    yield "roll_family", figures.roll_family_figure(fam, "speed")
    yield "difference", figures.difference_figure({"A": run, "B": simulate_corrected(S, AccelerationOptions(
        friction_coefficient=0.9))})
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


def _rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)


def test_setup_colours_never_collide_with_limit_or_gear_colours():
    a, b = figures.COLOURS["A"], figures.COLOURS["B"]
    others = list(figures.LIMIT_COLOURS.values()) + figures.GEAR_COLOURS + ["#000000"]
    for c in (a, b):
        assert min(np.linalg.norm(_rgb(c) - _rgb(o)) for o in others) > 60, c
    assert np.linalg.norm(_rgb(a) - _rgb(b)) > 100
    # Gear colours are distinct from each other and from the thrust panel's limit lines.
    gears = figures.GEAR_COLOURS
    assert min(np.linalg.norm(_rgb(g) - _rgb(h)) for i, g in enumerate(gears) for h in gears[i + 1:]) > 40
    for g in gears:
        for lim in ("wheelie", "traction", "shifting"):
            assert np.linalg.norm(_rgb(g) - _rgb(figures.LIMIT_COLOURS[lim])) > 60


def test_gearing_figure_one_colour_per_gear():
    curves = thrust_curves(S, np.linspace(1, 90, 60))
    f = figures.gearing_figure({"A": gearing_table(S), "B": gearing_table(S)}, {"A": curves, "B": curves}, 11000)
    for g in range(1, 7):
        lines = [tr for tr in f["data"] if tr["name"] in (f"A gear {g}", f"B gear {g}")]
        assert len(lines) == 4 and {tr["line"]["color"] for tr in lines} == {figures.gear_colour(g)}
        assert [tr["line"]["dash"] for tr in lines if tr["name"].startswith("B")] == ["dash", "dash"]
    assert len({figures.gear_colour(g) for g in range(1, 7)}) == 6
    two = figures.two_gears_figure({"gear 1": simulate_corrected(S, AccelerationOptions(shifting=False)),
                                    "gear 3": simulate_corrected(S, AccelerationOptions(shifting=False,
                                                                                        start_gear=3))})
    assert [tr["line"]["color"] for tr in two["data"][::2]] == [figures.gear_colour(1), figures.gear_colour(3)]


def _grid(values, metric="time_0_200"):
    z = np.asarray(values, dtype=float)
    front, rear = np.broadcast_arrays(np.arange(14, 14 + z.shape[0])[:, None], np.arange(38, 38 + z.shape[1])[None])
    return {metric: z, "front": front, "rear": rear}


def test_heatmap_names_and_rings_the_best_cells_ties_at_shown_precision():
    g = _grid([[7.80, 7.731], [7.734, np.nan]])
    assert figures.best_cells(g, "time_0_200") == [(14, 39), (15, 38)]      # 7.731 and 7.734 both show 7.73
    h = figures.heatmap_figure(g, "time_0_200")
    ring = h["data"][1]
    assert list(ring["x"]) == [39, 38] and list(ring["y"]) == [14, 15]
    assert "lower is better" in h["layout"]["title"]["text"] and "Best: 14/39, 15/38" in h["layout"]["title"]["text"]
    assert "7.73 s" in h["layout"]["title"]["text"]
    top = _grid([[80.0, 82.0]], "top_speed")          # m/s: 288.0 and 295.2 km/h, higher is better
    assert figures.best_cells(top, "top_speed") == [(14, 39)]
    assert "higher is better" in figures.heatmap_figure(top, "top_speed")["layout"]["title"]["text"]
    none = figures.heatmap_figure(_grid([[np.nan]]), "time_0_200")
    assert "No pair reaches it" in none["layout"]["title"]["text"]


def test_heatmap_scores_every_metric_and_labels_every_tooth():
    g = sprocket_grid(S, np.arange(12, 19), np.arange(34, 53), AccelerationOptions(duration=12.0))
    for metric, (label, unit, scale, _, lower) in figures.GRID_METRICS.items():
        h = as_figure(figures.heatmap_figure, g, metric)
        z = np.asarray(h.data[0].z, dtype=float)
        assert np.allclose(z, g[metric] * scale, equal_nan=True), metric
        assert h.layout.xaxis.tickmode == "linear" and h.layout.xaxis.dtick == 1 and h.layout.xaxis.tick0 == 34
        assert h.layout.yaxis.dtick == 1 and h.layout.yaxis.tick0 == 12
        assert h.data[0].textfont.size == 9                     # 19 columns: the smaller cell text
        f, r = figures.best_cells(g, metric)[0]
        best = np.nanmin(z) if lower else np.nanmax(z)
        assert z[f - 12, r - 34] == pytest.approx(best, abs=0.01 if unit == "s" else 0.1)


def test_difference_figure_matches_the_metrics():
    from motodyn_core.rectilinear import compute_metrics

    a = simulate_corrected(S)
    b = simulate_corrected(dataclasses.replace(S, chassis=dataclasses.replace(S.chassis, rear_mass=260.0)))
    f = figures.difference_figure({"A": a, "B": b})
    dist, speed = f["data"]
    ma, mb = compute_metrics(a), compute_metrics(b)
    at_402 = np.interp(402.336, dist["x"], dist["y"])
    assert at_402 == pytest.approx(mb.time_quarter_mile - ma.time_quarter_mile, abs=0.01)
    at_100 = np.interp(100.0, speed["x"], speed["y"])
    assert at_100 == pytest.approx(mb.time_0_100 - ma.time_0_100, abs=0.01)
    assert np.nanmin(dist["y"]) >= -1e-9 and np.nanmax(dist["y"]) > 0.05       # heavier B is behind
    same = figures.difference_figure({"A": a, "B": a})
    assert np.nanmax(np.abs(same["data"][0]["y"])) == 0 and np.nanmax(np.abs(same["data"][1]["y"])) == 0


def test_roll_sweep_draws_display_units_with_units_on_the_axis():
    r = turn_corrected(S, np.radians([[20.0], [40.0]]), np.radians(np.linspace(1, 12, 20)))
    f = figures.roll_family_figure(r, "speed")
    assert f["layout"]["yaxis"]["title"]["text"] == "speed (km/h)"
    assert np.allclose(f["data"][1]["y"], r.speed[1] * 3.6)
    for attr, (name, unit, _) in figures.ROLL_QUANTITIES.items():
        title = figures.roll_family_figure(r, attr)["layout"]["yaxis"]["title"]["text"]
        assert title == f"{name} ({unit})" and "_" not in name.replace("R_cr", "").replace("N_f", "").replace(
            "N_r", "").replace("F_sf", "").replace("F_sr", "")


def test_published_run_above_the_rev_limit_is_flagged():
    one = figures.published_flags(simulate_published(S, 1), S)
    assert len(one) == 1 and "15,670 rpm" in one[0] and "11,000 rpm" in one[0]
    assert figures.published_flags(simulate_corrected(S), S) == []


def _overlap(a, b) -> float:
    return max(0.0, min(a[1], b[1]) - max(a[0], b[0]))


@pytest.mark.parametrize("build", ["acceleration", "turn", "tyre_forces", "gearing", "difference"])
def test_narrow_variants_stack_the_panels_readably(build):
    figs = dict(_every_figure())
    name = {"turn": "turn_figure", "tyre_forces": "tyre_forces_figure"}.get(build, build)
    fig = figs[name]
    variants = fig["layout"]["meta"]["narrow"]
    stacked = [v for v in variants if v["below"] == figures.NARROW][0]["layout"]
    panels = sorted(k for k in stacked if k.startswith("yaxis"))
    doms = [stacked[k]["domain"] for k in panels]
    assert all(stacked[k.replace("y", "x")]["domain"] == [0.0, 1.0] for k in panels)    # one column
    plot_h = stacked["height"] - stacked["margin"]["t"] - stacked["margin"]["b"]
    assert min((d[1] - d[0]) * plot_h for d in doms) >= 200                           # panels stay tall
    assert all(_overlap(d, e) == 0 for i, d in enumerate(doms) for e in doms[i + 1:])
    assert [a["y"] for a in stacked["annotations"]] == sorted((d[1] for d in doms), reverse=True)
    go.Figure({"data": fig["data"], "layout": {**fig["layout"], **stacked}})           # a valid layout


def test_charts_cannot_be_shared_and_export_under_their_names():
    import json
    import os

    from motodyn_ui import plot

    fig = plot.named(figures.thrust_steer_figure({"A": turn_corrected(S, np.radians(30.0), np.radians([2.0, 4.0]))}),
                     "cornering-figure-32", ["Ducati 848 (thesis)", "My 848"], "corrected")
    sent = json.loads(plot.spec(fig))["config"]
    assert sent["showSendToCloud"] is False and "sendChartToCloud" in sent["modeBarButtonsToRemove"]
    assert sent["plotlyServerURL"] == ""
    assert sent["toImageButtonOptions"]["filename"] == "motodyn_cornering-figure-32_corrected_ducati-848-thesis_vs_my-848"
    # The bundle the browser loads is plotly.py's own file, under the one URL built in plot.py.
    assert os.path.isfile(os.path.join(plot._BUNDLE_DIR, "plotly.min.js"))
    assert plot.BUNDLE_URL == f"component/{plot._BUNDLE.name}/plotly.min.js"
