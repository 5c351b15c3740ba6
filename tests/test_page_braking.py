"""AppTest: the Braking page (issue 13)."""

import dataclasses

import pytest

from motodyn_core import ducati_848, mass_properties
from motodyn_core.braking import BrakeOptions, brake
from tests.conftest import cli_out, app, chart, download, no_exception, trace

PAGE = "pages/braking.py"
S = ducati_848()


def test_defaults_both_brakes_and_front_only_from_100():
    at = app(PAGE)
    no_exception(at)
    fig = chart(at, "brake_fig")
    both, front = trace(fig, "A: both brakes"), trace(fig, "A: front brake only")
    # docs/model/laptime.md 2: 31.4 m with both brakes, 36.5 m with the front brake alone.
    assert both["x"][-1] == pytest.approx(brake(S, 100 / 3.6).total_distance) == pytest.approx(31.44, abs=0.01)
    assert front["x"][-1] == pytest.approx(36.5, abs=0.05)
    assert front["line"]["dash"] == "dot"
    decel = [t for t in fig["data"] if t["name"] == "A: both brakes" and t["yaxis"] == "y2"][0]
    # Ideal balance, grip-limited: a = mu g + 1/2 rho C_D A V^2 / m + f_w g.
    veh, v0 = S.vehicle, 100 / 3.6
    closed = (1.2 + veh.rolling_coefficient) * veh.gravity \
        + 0.5 * veh.air_density * veh.drag_area * v0 ** 2 / mass_properties(S).mass
    assert decel["y"][0] == pytest.approx(closed, rel=1e-9)
    df = at.table[0].value
    assert float(df.loc["distance, both brakes (m)", "A"]) == pytest.approx(31.44, abs=0.005)
    assert df.loc["limited by, both brakes", "A"] == "grip" and df.loc["limited by, front only", "A"] == "front grip"
    assert download(at, "brake_csv_A_both") == cli_out("brake", "--from-kmh", "100")
    assert download(at, "brake_csv_A_front-only") == cli_out("brake", "--from-kmh", "100", "--front-only")


def test_a_high_centre_of_gravity_lifts_the_rear_wheel():
    at = app(PAGE)
    at.slider(key="brake_cgh.A").set_value(0.9).run()
    no_exception(at)
    s = at.session_state["setup_A"]
    assert s.chassis.rear_cg_height == 0.9
    mp = mass_properties(s)
    # Stoppie: a = g (p - b)/h (with rolling resistance), below mu g = 11.8 m/s^2.
    stoppie = s.vehicle.gravity * (s.vehicle.wheelbase - mp.cg_from_rear) / mp.cg_height
    assert stoppie < 1.2 * s.vehicle.gravity
    df = at.table[0].value
    assert df.loc["limited by, both brakes", "A"] == "stoppie"
    run = brake(s, 100 / 3.6)
    assert float(df.loc["distance, both brakes (m)", "A"]) == pytest.approx(run.total_distance, abs=0.005)
    assert run.total_distance > 31.44


def test_speeds_friction_and_setup_b():
    at = app(PAGE)
    b = dataclasses.replace(S, name="B", vehicle=dataclasses.replace(S.vehicle, wheelbase=1.5))
    at.session_state["setup_B"] = b
    at.session_state["compare"] = True
    at.slider(key="brake_from").set_value(200.0)
    at.slider(key="brake_to").set_value(60.0)
    at.slider(key="brake_mu").set_value(1.45).run()
    at.checkbox(key="brake_engine").check().run()
    no_exception(at)
    opts = BrakeOptions(friction_coefficient=1.45, engine_braking=True)
    runs = {lab: brake(s, 200 / 3.6, 60 / 3.6, front, opts) for lab, s in (("A", S), ("B", b)) for front in (False,)}
    df = at.table[0].value
    for lab, run in runs.items():
        assert float(df.loc["distance, both brakes (m)", lab]) == pytest.approx(run.total_distance, abs=0.005)
    assert float(df.loc["distance, both brakes (m)", "B - A"]) == pytest.approx(
        runs["B"].total_distance - runs["A"].total_distance, abs=0.01)
    # A longer wheelbase moves the stoppie away: at mu 1.45 A lifts its rear wheel, B does not.
    assert df.loc["limited by, both brakes", "A"] == "stoppie" and df.loc["limited by, both brakes", "B"] == "grip"
    speed = trace(chart(at, "brake_fig"), "B: both brakes")
    assert speed["y"][0] == pytest.approx(200) and speed["y"][-1] == pytest.approx(60)


def test_end_speed_above_the_start_speed_is_refused_in_kmh():
    at = app(PAGE)
    at.slider(key="brake_to").set_value(150.0).run()
    no_exception(at)
    assert at.error[0].value.startswith("Cannot brake like this: the speed to brake down to (150 km/h) must be "
                                        "below the start speed (100 km/h)")
    assert "Showing the last valid result" in at.error[0].value
    assert trace(chart(at, "brake_fig"), "A: both brakes")["x"][-1] == pytest.approx(31.44, abs=0.01)
