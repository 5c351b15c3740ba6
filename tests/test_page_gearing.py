"""AppTest: gearing page (issue 5)."""

import dataclasses

import numpy as np
import pytest

from motodyn_core import ducati_848
from motodyn_core.gearing import gearing_table, sprocket_grid
from motodyn_core.tables import gearing_columns, to_csv
from tests.conftest import html_tables, app, chart, download, no_exception, trace, move


def test_defaults_render_all_parts():
    at = app("pages/gearing.py")
    no_exception(at)
    for key in ("gear_fig", "gear_heatmap"):
        assert chart(at, key)["data"]
    ref = gearing_table(ducati_848())
    table, change = html_tables(at)[:2]
    assert float(table.loc["6", "km/h at 10000 rpm"]) == pytest.approx(ref.speed_at_10000_rpm[5] * 3.6, abs=0.005)
    assert table.loc["6", "km/h at 10000 rpm"] == "258.94"
    assert list(table["rev-limited"]) == ["yes", "yes", "yes", "yes", "no", "no"]
    assert change.loc["front -1", "rear +0"] == f"{100 * (15 / 14 - 1):+.1f} %"
    assert download(at, "gear_csv_A") == to_csv(gearing_columns(gearing_table(ducati_848())))


def test_heatmap_matches_core_grid():
    at = app("pages/gearing.py")
    heat = trace(chart(at, "gear_heatmap"), "", 0)
    ref = sprocket_grid(ducati_848(), np.arange(13, 18), np.arange(36, 49))
    assert np.allclose(np.asarray(heat["z"], dtype=float).reshape(5, 13), ref["time_0_200"])
    move(at, "selectbox", "grid_metric", "top_speed")
    heat = trace(chart(at, "gear_heatmap"), "", 0)
    assert np.allclose(np.asarray(heat["z"], dtype=float).reshape(5, 13), ref["top_speed"] * 3.6)
    csv = download(at, "gear_grid_csv").splitlines()
    assert len(csv) == 1 + 65 and csv[0].startswith("front_teeth,rear_teeth,time_0_100_s,time_0_200_s")


def test_rear_sprocket_slider_changes_speeds():
    at = app("pages/gearing.py")
    move(at, "slider", "gear_rear.A", 44)
    no_exception(at)
    s = ducati_848()
    s44 = dataclasses.replace(s, transmission=dataclasses.replace(s.transmission, rear_sprocket=44))
    table = html_tables(at)[0]
    assert float(table.loc["6", "km/h at 10000 rpm"]) == pytest.approx(
        gearing_table(s44).speed_at_10000_rpm[5] * 3.6, abs=0.005)
    six = trace(chart(at, "gear_fig"), "A gear 6")     # the speed panel's line comes first
    assert np.max(six["y"]) == pytest.approx(gearing_table(s44).speed_at_rev_limit[5] * 3.6)


def test_moving_a_sprocket_does_not_rescore_the_grid(monkeypatch):
    from motodyn_ui import cached

    calls = []
    real = cached.sprocket_grid
    monkeypatch.setattr(cached, "sprocket_grid", lambda *a, **kw: calls.append(1) or real(*a, **kw))
    cached.grid.clear()
    at = app("pages/gearing.py")
    move(at, "slider", "gear_rear.A", 44)
    move(at, "slider", "gear_front.A", 14)
    assert len(calls) == 1          # the grid sweeps the sprockets itself
    move(at, "slider", "gear_primary.A", 1.9)
    no_exception(at)
    assert len(calls) == 2          # but depends on the rest of the setup


def test_heatmap_scores_every_csv_metric_and_names_the_best():
    at = app("pages/gearing.py")
    ref = sprocket_grid(ducati_848(), np.arange(13, 18), np.arange(36, 49))
    assert at.selectbox(key="grid_metric").options == [
        "0-100 km/h time (s, lower is better)", "0-200 km/h time (s, lower is better)",
        "1/4 mile time (s, lower is better)", "top speed (km/h, higher is better)"]
    for metric in ("time_0_100", "time_quarter_mile"):
        move(at, "selectbox", "grid_metric", metric)
        no_exception(at)
        fig = chart(at, "gear_heatmap")
        z = np.round(ref[metric], 2)
        i, j = np.nonzero(z == np.nanmin(z))
        assert f"Best: {13 + i[0]}/{36 + j[0]}" in fig["layout"]["title"]["text"]
        assert f"{np.nanmin(ref[metric]):.2f} s" in fig["layout"]["title"]["text"]
        assert list(fig["data"][1]["x"]) == [36 + b for b in j] and list(fig["data"][1]["y"]) == [13 + a for a in i]
    assert at.slider(key="grid_rear").max == 52 and at.slider(key="gear_rear.A").max == 52


def test_editing_b_with_the_overlay_off_says_so():
    at = app("pages/gearing.py")
    at.session_state["edit_target"] = "B"
    at.run()
    assert any("sliders edit setup B" in w.value for w in at.warning)


@pytest.mark.parametrize("which", ["A", "B"])
@pytest.mark.parametrize("kind, key, values", [
    ("slider", "gear_front", [14, 16]), ("slider", "gear_rear", [40, 47]), ("slider", "gear_primary", [1.9, 1.7]),
    ("slider", "grid_front", [(14, 16), (13, 17)]), ("slider", "grid_rear", [(38, 44), (36, 48)]),
    ("selectbox", "grid_metric", ["top_speed", "time_0_100"])])
def test_each_control_reruns_all_it_changes(kind, key, values, which):
    # Each control reruns only some fragments (issue 14, section 7): the page after each move must be the
    # page of a full run (tests.conftest.move), for setup A and for setup B overlaid.
    at = app("pages/gearing.py")
    at.session_state["edit_target"], at.session_state["compare"] = which, True
    at.run()
    move(at, "slider", f"gear_rear.{which}", 42)   # a setup's first edit renames it: the whole page reruns
    key = f"{key}.{which}" if key.startswith("gear_") else key
    for value in values:
        move(at, kind, key, value)


def test_lap_grid_controls_rerun_all_they_change():
    at = app("pages/gearing.py")
    at.toggle(key="grid_lap").set_value(True).run()
    move(at, "slider", "gear_primary.A", 1.9)
    for kind, key, value in [("radio", "grid_lap_line", "centre"), ("selectbox", "grid_lap_track", "brands-hatch"),
                             ("slider", "gear_primary.A", 1.8), ("slider", "grid_rear", (40, 44))]:
        move(at, kind, key, value)
    assert chart(at, "gear_lap_heatmap")["data"]
