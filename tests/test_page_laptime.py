"""AppTest: the Lap time page (issue 13)."""

import dataclasses
import math

import numpy as np
import pytest

from motodyn_core import ducati_848, tracks
from motodyn_core.laptime import LapOptions, lap
from motodyn_ui import cached_lap
from motodyn_ui.figures import decimate
from motodyn_ui.figures_lap import DISTANCE_POINTS, LIMIT_NAMES, lap_time_text
from tests.conftest import cli_out, ROOT, app, chart, download, no_exception, trace, move

PAGE = "pages/laptime.py"
S = ducati_848()


def table(at):
    """The lap and sector table: rows by label, columns A (, B, B - A)."""
    return at.table[0].value


def sectors(at):
    df = table(at)
    return df[df.index.str.startswith("S")]


def test_defaults_match_the_core_and_the_cli():
    at = app(PAGE)
    no_exception(at)
    ref = lap(S, tracks.load_track("sepang", "race"))
    speed = trace(chart(at, "lap_speed"), "A: ")
    x, y = decimate(ref.distance, ref.speed * 3.6, DISTANCE_POINTS)
    assert np.allclose(speed["x"], x) and np.allclose(speed["y"], y)
    assert lap_time_text(ref.lap_time) in speed["name"] == f"A: {S.name} (2:24.652)"
    summary = table(at)
    assert summary.loc["lap time (m:s)", "A"] == "2:24.652"
    assert float(summary.loc["top speed (km/h)", "A"]) == pytest.approx(ref.top_speed * 3.6, abs=0.005)
    assert [float(t) for t in sectors(at)["A"]] == pytest.approx(list(ref.sector_times), abs=0.005)
    # The download is what `python -m motodyn_core lap` prints for the same lap.
    assert download(at, "lap_csv_A").rstrip("\n") == cli_out("lap", "--track", "sepang", "--line", "race").rstrip("\n")
    captions = " ".join(c.value for c in at.caption)
    assert "TUMFTM racetrack-database" in captions and "LGPL-3.0" in captions
    assert "OpenStreetMap contributors, ODbL" in captions
    m = chart(at, "lap_map")
    assert m["layout"]["yaxis"]["scaleanchor"] == "x" and m["layout"]["yaxis"]["scaleratio"] == 1
    at.radio(key="lap_view").set_value("gg").run()
    no_exception(at)
    gg = chart(at, "lap_gg")
    assert [t["name"] for t in gg["data"]] == ["A: envelope at 80 km/h", "A: envelope at 160 km/h",
                                               "A: envelope at 240 km/h", "A: lap points"]


def test_sliders_edit_the_setup_and_the_options_change_the_lap():
    at = app(PAGE)
    move(at, "slider", "lap_rear.A", 44)
    assert at.session_state["setup_A"].transmission.rear_sprocket == 44
    track = tracks.load_track("sepang", "race")
    s44 = dataclasses.replace(S, transmission=dataclasses.replace(S.transmission, rear_sprocket=44))
    assert lap_time_text(lap(s44, track).lap_time) in trace(chart(at, "lap_speed"), "A: ")["name"]
    move(at, "slider", "lap_mu", 1.0)
    move(at, "slider", "lap_lean", 50.0)
    slow = lap(s44, track, LapOptions(friction_coefficient=1.0, lean_limit=math.radians(50.0)))
    assert table(at).loc["lap time (m:s)", "A"] == lap_time_text(slow.lap_time)
    assert slow.lap_time > lap(s44, track).lap_time
    assert float(table(at).loc["largest lean (deg)", "A"]) <= 50.0


def test_setup_b_overlaid_with_the_time_it_gains():
    at = app(PAGE)
    b = dataclasses.replace(S, name="B lighter",
                            chassis=dataclasses.replace(S.chassis, rear_mass=S.chassis.rear_mass - 20))
    at.session_state["setup_B"] = b
    at.session_state["compare"] = True
    at.run()
    no_exception(at)
    track = tracks.load_track("sepang", "race")
    la, lb = lap(S, track), lap(b, track)
    fig = chart(at, "lap_speed")
    assert [t.get("line", {}).get("dash") for t in fig["data"][:2]] == [None, "dash"]
    delta = trace(fig, "B - A time")
    assert delta["y"][-1] == pytest.approx(lb.lap_time - la.lap_time, abs=1e-9) and lb.lap_time < la.lap_time
    summary = table(at)
    assert float(summary.loc["lap time (s)", "B - A"]) == pytest.approx(lb.lap_time - la.lap_time, abs=0.005)
    assert summary.loc["lap time (m:s)", "B - A"] == ""          # a text has no difference
    assert [float(t) for t in sectors(at)["B - A"]] == pytest.approx(list(lb.sector_times - la.sector_times), abs=0.006)
    assert download(at, "lap_csv_B").startswith("distance_m,speed_kmh,gear")
    at.radio(key="lap_view").set_value("gg").run()
    assert {t["name"] for t in chart(at, "lap_gg")["data"]} >= {"A: lap points", "B: lap points"}


def test_circuit_line_and_the_map_coloured_by_limit():
    at = app(PAGE)
    at.selectbox(key="lap_track").set_value("brands-hatch").run()
    move(at, "radio", "lap_line", "centre")
    at.radio(key="lap_view").set_value("limit").run()
    no_exception(at)
    ref = lap(S, tracks.load_track("brands-hatch", "centre"))
    assert table(at).loc["lap time (m:s)", "A"] == lap_time_text(ref.lap_time)
    assert lap_time_text(ref.lap_time).startswith("1:50.2")         # docs/model/laptime.md 5: 1:50.24
    names = {t["name"] for t in chart(at, "lap_map")["data"]}
    assert {LIMIT_NAMES[n] for n in set(ref.limit)} <= names
    assert {"left edge", "right edge"} <= names                    # the centre line has widths
    assert any("Brands Hatch" in c.value and "9 numbered turns" in c.value for c in at.caption)


def test_upload_a_track_and_a_bad_file_gets_the_cores_message():
    at = app(PAGE)
    at.selectbox(key="lap_track").set_value("custom").run()
    no_exception(at)
    assert "Upload a track" in at.info[0].value
    assert not [el for el in at.get("bidi_component") if el.proto.id.endswith("lap_speed")]
    data = (ROOT / "motodyn_core/data/tracks/Spielberg_raceline.csv").read_bytes()
    at.get("file_uploader")[0].set_value(("ring.csv", data, "text/csv")).run()
    no_exception(at)
    ref = lap(S, tracks.track_from_csv(data, name="ring"))
    assert table(at).loc["lap time (m:s)", "A"] == lap_time_text(ref.lap_time)
    assert any(c.value.startswith("Your track ring:") for c in at.caption)
    assert not any("TUMFTM" in c.value for c in at.caption)       # the user's own data, not the shipped
    # A line that does not close: the core's message, and the last good track stays.
    rows = "\n".join(f"{100 * math.cos(t):.3f},{100 * math.sin(t):.3f}" for t in np.linspace(0, 5, 60))
    at.get("file_uploader")[0].set_value(("open.csv", f"x_m,y_m\n{rows}\n".encode(), "text/csv")).run()
    no_exception(at)
    assert "open.csv was not loaded: track is not closed" in at.error[0].value
    assert table(at).loc["lap time (m:s)", "A"] == lap_time_text(ref.lap_time)
    at.get("file_uploader")[0].set_value(("notes.csv", b"\xff\xfe not text", "text/csv")).run()
    assert "not UTF-8" in at.error[0].value
    assert not any("nan" in str(v).lower() for v in table(at).values.ravel())


def test_gearing_grid_scored_by_lap_time():
    at = app("pages/gearing.py")
    assert not [el for el in at.get("bidi_component") if el.proto.id.endswith("gear_lap_heatmap")]
    at.toggle(key="grid_lap").set_value(True).run()
    move(at, "selectbox", "grid_lap_track", "brands-hatch")
    no_exception(at)
    heat = chart(at, "gear_lap_heatmap")["data"][0]
    z = np.asarray(heat["z"], dtype=float).reshape(5, 13)
    assert list(heat["y"]) == list(range(13, 18)) and list(heat["x"]) == list(range(36, 49))
    # A cell of the batched grid is the single lap with that pair (rows front, columns rear).
    track = tracks.load_track("brands-hatch", "race")
    pair = dataclasses.replace(S, transmission=dataclasses.replace(S.transmission, front_sprocket=14, rear_sprocket=44))
    assert z[1, 8] == pytest.approx(lap(pair, track).lap_time, rel=1e-6)
    best = np.unravel_index(np.argmin(z), z.shape)
    assert f"best {13 + best[0]}/{36 + best[1]}" in chart(at, "gear_lap_heatmap")["layout"]["title"]["text"]
    assert download(at, "gear_lap_grid_csv").splitlines()[0] == "front_teeth,rear_teeth,lap_time_s"


def test_cached_lap_carries_its_setups_name():
    track = tracks.load_track("brands-hatch", "race")
    a = cached_lap.lap_of(S, track, LapOptions())
    b = cached_lap.lap_of(dataclasses.replace(S, name="other"), track, LapOptions())
    assert (a.setup_name, b.setup_name) == (S.name, "other")
    assert a.lap_time == b.lap_time == lap(S, track).lap_time


@pytest.mark.parametrize("which", ["A", "B"])
def test_each_control_reruns_all_it_changes(which):
    # Each control reruns only the lap (issue 14, section 7): the page after each move must be the page of a
    # full run (tests.conftest.move), for setup A and for setup B overlaid.
    at = app(PAGE)
    at.session_state["edit_target"], at.session_state["compare"] = which, True
    at.run()
    move(at, "slider", f"lap_rear.{which}", 42)   # a setup's first edit renames it: the whole page reruns
    for kind, key, value in [("slider", f"lap_front.{which}", 14), ("slider", f"lap_mass.{which}", 230.0),
                             ("slider", f"lap_cda.{which}", 0.4), ("slider", f"lap_cgh.{which}", 0.6),
                             ("slider", "lap_mu", 1.1), ("slider", "lap_lean", 60.0), ("radio", "lap_line", "centre"),
                             ("radio", "lap_view", "limit")]:
        move(at, kind, key, value)
