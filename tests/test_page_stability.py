"""AppTest: the Stability page (issue 12)."""

import dataclasses
import math

import numpy as np
import pytest

from motodyn_core import ducati_848, sharp, whipple
from motodyn_core import stability as stab
from motodyn_core.tables import KMH, response_columns, stability_columns, to_csv
from tests.conftest import app, chart, download, no_exception, trace, move

PAGE = "pages/stability.py"
SHAPES, RESPONSE = "Mode shapes", "Response to a push on the handlebar"


def ducati():
    return sharp.from_setup(ducati_848())


def default_speeds():
    return np.linspace(5.0 * KMH, 300.0 * KMH, 150)     # as the page: km/h times KMH


def table(at) -> dict:
    """The critical-speed table (Markdown): {row label: {column: cell text}}."""
    md = [m.value for m in at.markdown if m.value.startswith("| |")]
    assert len(md) == 1, "no critical-speed table"
    lines = [[c.strip() for c in line.strip("|").split("|")] for line in md[0].splitlines()]
    head, body = lines[0][1:], lines[2:]
    return {row[0]: dict(zip(head, row[1:])) for row in body}


@pytest.fixture(scope="module")
def page():
    at = app(PAGE)
    no_exception(at)
    return at


def view(name: str):
    at = app(PAGE)
    at.radio(key="stab_view").set_value(name).run()
    no_exception(at)
    return at


def test_root_locus_is_the_core_modes(page):
    fig = chart(page, "stab_locus")
    ref = sharp.modes(ducati(), default_speeds())
    for name in ("wobble", "weave", "capsize"):
        tr = trace(fig, f"A: {name}")
        mode = ref.mode(name, real_pair=True)
        assert np.allclose(tr["x"], default_speeds() * 3.6)
        assert np.allclose(tr["y"], mode.real, equal_nan=True)
    freq = [t for t in fig["data"] if t["name"] == "A: wobble" and t["yaxis"] == "y3"][0]
    assert np.allclose(freq["y"], ref.mode("wobble").frequency_hz)
    assert 6.0 < np.nanmin(freq["y"]) and np.nanmax(freq["y"]) < 12.0
    # the three named modes' critical speeds are marked, and the stable half plane is shaded
    notes = " ".join(a["text"] for a in fig["layout"]["annotations"])
    assert "weave 21 km/h" in notes and "capsize 35 km/h" in notes and "wobble 174 km/h" in notes
    assert any(s["type"] == "rect" and s.get("y1") == 0 for s in fig["layout"]["shapes"])


def test_table_of_critical_speeds(page):
    rows = table(page)
    crit = sharp.critical_speeds(ducati(), 0.5, 300 / 3.6)
    assert rows["weave becomes stable at (km/h)"]["A"] == f"{crit.weave * 3.6:.2f}"
    assert rows["capsize becomes unstable at (km/h)"]["A"] == f"{crit.capsize * 3.6:.2f}"
    assert rows["wobble becomes unstable at (km/h)"]["A"] == f"{crit.wobble * 3.6:.2f}"
    from motodyn_ui import cached_stability as cs
    wobble = sharp.modes(ducati(), np.linspace(0.5, 300 * KMH, cs.SUMMARY_POINTS)).mode("wobble")
    assert rows["wobble: least damping ratio"]["A"] == f"{wobble.damping_ratio.min():.2f}"
    assert float(rows["weave: least damping ratio above that speed"]["A"]) > 0


def test_mode_shapes_and_words():
    page = view(SHAPES)
    fig = chart(page, "stab_shapes")
    m = sharp.modes(ducati(), [100 * KMH])
    ref = stab.mode_shape(m, "wobble", reference="steer")
    arrows = [t for t in fig["data"] if t["subplot"] == "polar2"]
    assert [t["name"] for t in arrows] == ["roll", "steer", "yaw", "lateral / wheelbase"]
    assert arrows[1]["r"][1] == pytest.approx(1.0)                # wobble: the steer moves most
    for i, t in enumerate(arrows):
        assert t["theta"][1] == pytest.approx(math.degrees(ref.phase[0, i]), abs=1e-9)
    assert all(t["r"][1] < 0.2 for t in arrows if t["name"] != "steer")
    text = " ".join(md.value for md in page.markdown)
    assert "**Weave**" in text and "**Wobble**" in text and "**Capsize**" in text


def test_response_shows_countersteering():
    page = view(RESPONSE)
    fig = chart(page, "stab_resp")
    t = stab.time_grid(5.0, 0.01)
    res = sharp.steer_torque_response(ducati(), 60 * KMH, stab.pulse(t, 10.0, 0.2), t)
    roll = trace(fig, "A")
    assert roll["yaxis"] == "y"
    assert min(roll["y"]) == pytest.approx(np.degrees(res.roll).min())       # decimation keeps extremes
    path = [tr for tr in fig["data"] if tr["xaxis"] == "x4"][0]
    assert path["x"][-1] == pytest.approx(res.y[-1]) and path["y"][-1] == pytest.approx(res.x[-1])
    words = " ".join(md.value for md in page.markdown)
    assert "That is **countersteering**" in words and "steers right" in words and "leans left" in words
    assert download(page, "stab_csv_resp_A") == to_csv(response_columns(res))


def test_locus_csv_is_what_is_plotted(page):
    assert download(page, "stab_csv_locus_A") == to_csv(stability_columns(sharp.modes(ducati(), default_speeds())))


def test_sliders_edit_the_setup():
    at = app(PAGE)
    before = table(at)["wobble becomes unstable at (km/h)"]["A"]
    at.slider(key="stab_damper.A").set_value(9.0).run()
    no_exception(at)
    assert at.session_state["setup_A"].chassis.steering_damping == 9.0
    assert float(table(at)["wobble becomes unstable at (km/h)"]["A"]) > float(before) + 5
    move(at, "slider", "stab_caster.A", 24.0)
    move(at, "slider", "stab_relax_f.A", 0.3)
    move(at, "slider", "stab_rear_cg.A", 0.55)
    no_exception(at)
    c = at.session_state["setup_A"].chassis
    assert (math.degrees(c.caster), c.front_relaxation_length, c.rear_cg_from_rear) == pytest.approx((24.0, 0.3, 0.55))
    at.radio(key="stab_view").set_value(RESPONSE).run()
    at.slider(key="stab_pulse").set_value(0.5).run()
    at.slider(key="stab_motorcycle_torque").set_value(-10.0).run()
    no_exception(at)
    assert "steers left" in " ".join(md.value for md in at.markdown)


def test_overlay_b_and_difference_column():
    at = app(PAGE)
    at.session_state["compare"] = True
    at.session_state["edit_target"] = "B"
    at.run()
    at.slider(key="stab_front_izz.B").set_value(0.8).run()
    no_exception(at)
    names = [t["name"] for t in chart(at, "stab_locus")["data"]]
    assert "A: wobble" in names and "B: wobble" in names
    rows = table(at)
    row = rows["wobble becomes unstable at (km/h)"]
    assert float(row["B - A"]) == pytest.approx(float(row["B"]) - float(row["A"]), abs=0.011)
    assert float(row["B"]) != float(row["A"])
    assert "stab_csv_locus_B" in " ".join(b.proto.id for b in at.get("download_button"))
    at.radio(key="stab_view").set_value(RESPONSE).run()
    assert "stab_csv_resp_B" in " ".join(b.proto.id for b in at.get("download_button"))
    assert [t["line"]["dash"] for t in chart(at, "stab_resp")["data"] if t["yaxis"] == "y"] == [None, "dash"]


def test_benchmark_bicycle():
    at = app(PAGE)
    at.radio(key="stab_machine").set_value("bicycle").run()
    no_exception(at)
    rows = table(at)
    col = "Benchmark bicycle"
    assert rows["weave becomes stable at (km/h)"][col] == f"{4.29238253634111 * 3.6:.2f}"
    assert rows["capsize becomes unstable at (km/h)"][col] == f"{6.02426201538837 * 3.6:.2f}"
    assert not any(r.startswith("wobble") for r in rows)
    fig = chart(at, "stab_locus")
    v = np.linspace(0.0, 40.0 * KMH, 150)
    ref = whipple.modes(whipple.BENCHMARK, v)
    assert np.allclose(trace(fig, "Benchmark bicycle: castering")["y"], ref.mode("castering").real)
    assert at.slider(key="stab_caster.A").proto.disabled
    assert "25 parameters are fixed" in at.info[0].value


def test_setup_the_model_cannot_use():
    at = app(PAGE)
    s = ducati_848()
    bad = dataclasses.replace(s, chassis=dataclasses.replace(s.chassis, rear_roll_inertia=0.0))
    at.session_state["setup_B"] = bad
    at.session_state["compare"] = True
    at.run()
    no_exception(at)
    assert len(at.error) == 1 and "Setup B cannot be used" in at.error[0].value
    assert "rear_roll_inertia" in at.error[0].value
    names = [t["name"] for t in chart(at, "stab_locus")["data"]]
    assert "A: wobble" in names and not any(n.startswith("B:") for n in names)
    assert "nan" not in str(table(at)).lower()


@pytest.mark.parametrize("damping, caster_deg, relax", [(6.8, 27.0, 0.244), (3.0, 23.0, 0.3), (20.0, 30.0, 0.15)])
def test_table_crossings_are_the_core_critical_speeds(damping, caster_deg, relax):
    from motodyn_ui import cached_stability as cs
    s = ducati_848()
    s = dataclasses.replace(s, chassis=dataclasses.replace(s.chassis, steering_damping=damping,
                                                           caster=math.radians(caster_deg),
                                                           front_relaxation_length=relax))
    grid = sharp.modes(sharp.from_setup(s), np.linspace(cs.SUMMARY_MIN_MOTORCYCLE, cs.SUMMARY_MAX, cs.SUMMARY_POINTS))
    got = cs._crossings(s, grid)
    ref = sharp.critical_speeds(sharp.from_setup(s), cs.SUMMARY_MIN_MOTORCYCLE, cs.SUMMARY_MAX)
    for name in ("weave", "capsize", "wobble"):
        want = getattr(ref, name)
        assert (got[name] is None) == (want is None)
        if want is not None:
            assert got[name] == pytest.approx(want, abs=1e-6)


@pytest.mark.parametrize("which", ["A", "B"])
@pytest.mark.parametrize("view, own", [
    ("Root locus and critical speeds", [("stab_motorcycle_range", (10.0, 200.0))]),
    ("Mode shapes", [("stab_motorcycle_shape_speed", 150.0)]),
    (RESPONSE, [("stab_motorcycle_resp_speed", 80.0), ("stab_motorcycle_torque", -5.0), ("stab_pulse", 0.4)])])
def test_each_control_reruns_all_it_changes(which, view, own):
    # The setup sliders and each view's own sliders rerun only the view (issue 14, section 7): the page after
    # each move must be the page of a full run (tests.conftest.move), for setup A and for setup B overlaid.
    at = app(PAGE)
    at.session_state["edit_target"], at.session_state["compare"] = which, True
    at.run()
    at.radio(key="stab_view").set_value(view).run()
    move(at, "slider", f"stab_damper.{which}", 9.0)   # a setup's first edit renames it: the whole page reruns
    for key, value in [("stab_caster", 25.0), ("stab_trail", 0.1), ("stab_relax_r", 0.3), ("stab_front_mass", 35.0),
                       ("stab_front_izz", 0.9)]:
        move(at, "slider", f"{key}.{which}", value)
    for key, value in own:
        move(at, "slider", key, value)
