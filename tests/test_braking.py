"""Straight-line braking (issue 13): closed forms with and without drag, loads, engine braking, CLI."""

import csv
import io
import json
import math

import numpy as np
import pytest

from motodyn_core import ValidationError, ducati_848
from motodyn_core.braking import BrakeOptions, brake, brake_deceleration
from motodyn_core.cli import main
from motodyn_core.machine import mass_properties

SETUP = ducati_848()
MP = mass_properties(SETUP)
M, B, H = MP.mass, MP.cg_from_rear, MP.cg_height
P, G = SETUP.vehicle.wheelbase, SETUP.vehicle.gravity
F_W = SETUP.vehicle.rolling_coefficient
K_DRAG = 0.5 * SETUP.vehicle.air_density * SETUP.vehicle.drag_area
BARE = dict(aerodynamic_drag=False, rolling_resistance=False)


@pytest.mark.parametrize("mu, front_only, a, limit", [
    (1.0, False, 1.0 * G, "grip"),
    (2.0, False, G * (P - B) / H, "stoppie"),            # Table 4's stoppie, b from the rear contact
    (0.8, True, 0.8 * G * B / P / (1 - 0.8 * H / P), "front_grip"),   # mu N_f, N_f with load transfer
    (2.0, True, G * (P - B) / H, "stoppie"),
])
def test_closed_forms_without_drag(mu, front_only, a, limit):
    opts = BrakeOptions(friction_coefficient=mu, **BARE)
    for v0, v1 in ((100 / 3.6, 0.0), (250 / 3.6, 80 / 3.6)):
        run = brake(SETUP, v0, v1, front_only, opts)
        assert run.limited_by == limit
        assert run.total_distance == pytest.approx((v0 ** 2 - v1 ** 2) / (2 * a), rel=1e-9)
        assert run.total_time == pytest.approx((v0 - v1) / a, rel=1e-9)
        assert run.deceleration == pytest.approx(np.full(run.time.size, a), rel=1e-12)
        assert run.speed[-1] == pytest.approx(v1, abs=1e-9)
        assert run.distance[-1] == pytest.approx(run.total_distance, rel=1e-12)


def test_drag_and_rolling_resistance_closed_form():
    # m dV/dt = -(F + k V^2), F = B + f m g constant: t = m/sqrt(kF) atan(V0 sqrt(k/F)),
    # x = m/(2k) ln(1 + k V0^2/F).
    v0 = 250 / 3.6
    run = brake(SETUP, v0, 0.0, False, BrakeOptions(friction_coefficient=1.0))
    force = 1.0 * M * G + F_W * M * G
    t = M / math.sqrt(K_DRAG * force) * math.atan(v0 * math.sqrt(K_DRAG / force))
    x = M / (2 * K_DRAG) * math.log(1 + K_DRAG * v0 ** 2 / force)
    assert run.total_time == pytest.approx(t, rel=1e-6)
    assert run.total_distance == pytest.approx(x, rel=1e-6)
    bare = brake(SETUP, v0, 0.0, False, BrakeOptions(friction_coefficient=1.0, **BARE))
    assert run.total_distance < 0.95 * bare.total_distance


def test_loads_on_the_uniform_time_grid():
    run = brake(SETUP, 30.0, 0.0, False, BrakeOptions(time_step=0.02))
    dt = np.diff(run.time)
    assert np.ptp(dt) < 1e-12 and dt[0] <= 0.02
    assert run.front_load + run.rear_load == pytest.approx(np.full(run.time.size, M * G), rel=1e-12)
    braking = M * run.deceleration - K_DRAG * run.speed ** 2 - F_W * M * G
    assert run.front_load == pytest.approx(M * G * (B + F_W * H) / P + braking * H / P, rel=1e-12)
    assert np.all(np.diff(run.speed) < 0) and np.all(np.diff(run.distance) > 0)
    stoppie = brake(SETUP, 30.0, 0.0, False, BrakeOptions(friction_coefficient=2.0))
    assert stoppie.rear_load == pytest.approx(np.zeros(stoppie.time.size), abs=1e-9)


def test_engine_braking_helps_only_the_front_brake_alone():
    on = BrakeOptions(engine_braking=True)
    both, both_eb = brake(SETUP, 40.0), brake(SETUP, 40.0, options=on)
    assert both_eb.total_distance == both.total_distance
    front, front_eb = brake(SETUP, 40.0, front_only=True), brake(SETUP, 40.0, front_only=True, options=on)
    assert both.total_distance < front_eb.total_distance < front.total_distance
    # Below first gear's launch speed the clutch is pulled: front brake alone again.
    a_low, _ = brake_deceleration(SETUP, 5.0, front_only=True, options=on)
    a_low_off, _ = brake_deceleration(SETUP, 5.0, front_only=True)
    assert a_low == a_low_off


@pytest.mark.parametrize("args, field", [((0.0,), "from_speed"), ((30.0, 30.0), "to_speed"),
                                         ((30.0, -1.0), "to_speed"), ((float("nan"),), "from_speed"),
                                         ((30.0, 0.0, "yes"), "front_only")])
def test_bad_input(args, field):
    with pytest.raises(ValidationError) as exc:
        brake(SETUP, *args)
    assert exc.value.field == field


@pytest.mark.parametrize("kwargs", [dict(friction_coefficient=0.0), dict(engine_braking=1),
                                    dict(engine_braking_torque=-5.0), dict(time_step=0.0)])
def test_bad_options(kwargs):
    with pytest.raises(ValidationError) as exc:
        BrakeOptions(**kwargs)
    assert exc.value.field == next(iter(kwargs))


def test_cli_csv_and_summary(capsys):
    assert main(["brake", "--from-kmh", "100"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert list(rows[0])[:6] == ["time_s", "speed_kmh", "deceleration_ms2", "distance_m", "front_load_N",
                                 "rear_load_N"]
    run = brake(SETUP, 100 / 3.6)
    assert float(rows[-1]["distance_m"]) == pytest.approx(run.total_distance, rel=1e-9)
    assert float(rows[0]["speed_kmh"]) == 100.0 and float(rows[-1]["speed_kmh"]) == pytest.approx(0, abs=1e-9)
    assert main(["brake", "--from-kmh", "100", "--to-kmh", "50", "--front-only", "--summary"]) == 0
    rec = json.loads(capsys.readouterr().out)
    ref = brake(SETUP, 100 / 3.6, 50 / 3.6, True)
    assert rec["distance_m"] == pytest.approx(ref.total_distance, rel=1e-12)
    assert rec["time_s"] == pytest.approx(ref.total_time, rel=1e-12)
    assert rec["limited_by"] == "front_grip"


@pytest.mark.parametrize("argv", [["brake"], ["brake", "--from-kmh", "x"], ["brake", "--from-kmh", "-5"],
                                  ["brake", "--from-kmh", "50", "--to-kmh", "60"],
                                  ["brake", "--from-kmh", "50", "--mu", "9"]])
def test_cli_bad_input_exits_2_with_one_line(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and err.count("\n") == 1
