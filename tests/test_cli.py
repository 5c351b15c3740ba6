"""``python -m motodyn_core``: a public interface (issues 2-4)."""

import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest

from motodyn_core import ducati_848, setup_to_json
from motodyn_core.cli import main
from motodyn_core.rectilinear import AccelerationOptions, compute_metrics, simulate_corrected, simulate_published
from motodyn_core.turning import turn_corrected


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def rows(text):
    return list(csv.DictReader(io.StringIO(text)))


def test_tyre_json(capsys):
    code, out, _ = run(capsys, "tyre", "180/55-17")
    d = json.loads(out)
    assert code == 0
    assert (d["width_mm"], d["height_mm"], d["rim_mm"], d["diameter_mm"], d["radius_mm"],
            d["section_radius_mm"]) == (180.0, 99.0, 431.8, 629.8, 314.9, 90.0)


def test_setup_prints_default_and_reads_file(capsys, tmp_path):
    code, out, _ = run(capsys, "setup")
    assert code == 0 and json.loads(out)["published"]["mass"] == 260.0
    f = tmp_path / "s.json"
    d = json.loads(out)
    d["published"]["mass"] = 200.0
    f.write_text(json.dumps(d))
    code, out, _ = run(capsys, "setup", "--setup", str(f))
    assert json.loads(out)["published"]["mass"] == 200.0


def test_accel_csv_columns_and_numbers(capsys):
    code, out, _ = run(capsys, "accel", "--gear", "4", "--variant", "published")
    r = rows(out)
    assert code == 0 and len(r) == 3001
    for col in ("time_s", "speed_kmh", "acceleration_ms2", "drag_N", "engine_force_N", "front_load_N",
                "rear_load_N", "gear", "engine_rpm"):
        assert col in r[0]
    ref = simulate_published(ducati_848(), 4)
    assert float(r[-1]["speed_kmh"]) == pytest.approx(ref.speed[-1] * 3.6, rel=1e-10)
    assert r[0]["gear"] == "4"


def test_accel_flags_switch_extensions(capsys):
    _, out, _ = run(capsys, "accel", "--no-shift", "--gear", "2", "--no-rev-limiter", "--metrics")
    m = json.loads(out)
    ref = compute_metrics(simulate_corrected(ducati_848(), AccelerationOptions(
        shifting=False, start_gear=2, rev_limiter=False)))
    assert m["top_speed_kmh"] == pytest.approx(ref.top_speed * 3.6)
    assert m["top_speed_limit"] == "drag_equilibrium" and m["variant"] == "corrected"
    _, out, _ = run(capsys, "accel", "--shift-rpm", "9000", "--launch-rpm", "7000", "--mu", "1.0",
                    "--no-wheelie-limit", "--no-traction")
    r = rows(out)
    rpm = np.array([float(x["engine_rpm"]) for x in r])
    gear = np.array([int(x["gear"]) for x in r])
    assert rpm[0] == pytest.approx(7000) and rpm[gear < 6].max() == pytest.approx(9000, abs=20)
    assert min(float(x["front_load_N"]) for x in r) < 0


def test_gearing_csv(capsys):
    _, out, _ = run(capsys, "gearing")
    r = rows(out)
    assert len(r) == 6 and float(r[5]["speed_kmh_at_10000_rpm"]) == pytest.approx(258.94, abs=0.01)


def test_turn_csv(capsys):
    code, out, _ = run(capsys, "turn", "--roll", "20,30", "--steer", "1:5:2")
    r = rows(out)
    assert code == 0 and len(r) == 6
    for col in ("roll_deg", "steer_deg", "speed_ms", "radius_m", "yaw_rate_rads", "front_load_N",
                "rear_load_N", "front_lateral_N", "rear_lateral_N", "thrust_N", "torque_Nm", "valid",
                "reason", "torque_tyre_Nm", "torque_gyro_Nm", "torque_weight_Nm", "torque_centrifugal_Nm"):
        assert col in r[0]
    ref = turn_corrected(ducati_848(), np.radians(30), np.radians(3))
    row = [x for x in r if x["roll_deg"] == "30" and x["steer_deg"] == "3"][0]
    assert float(row["torque_Nm"]) == pytest.approx(ref.torque, rel=1e-10)
    assert float(row["speed_ms"]) == pytest.approx(ref.speed, rel=1e-10)


def test_turn_masked_rows(capsys):
    _, out, _ = run(capsys, "turn", "--roll", "0", "--steer", "5", "--variant", "published")
    r = rows(out)[0]
    assert r["valid"] == "false" and "straight running" in r["reason"] and r["torque_Nm"] == ""


@pytest.mark.parametrize("argv, words", [
    (["tyre", "abc"], "not a size code"),
    (["accel", "--gear", "0"], "gear = 0"),
    (["accel", "--gear", "x"], "invalid int value"),
    (["accel", "--shift-rpm", "12000"], "above the rev limit"),
    (["turn", "--roll", "30", "--steer", "a:b"], "expected numbers"),
    (["turn", "--roll", "30", "--steer", "5:1:1"], "stop >= start"),
    (["turn", "--roll", "30", "--steer", "1:2"], "expected numbers"),
    (["setup", "--setup", "/nonexistent.json"], "cannot read setup file"),
    (["nope"], "invalid choice"),
])
def test_bad_input_exit_2_one_line(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and words in err


def test_bad_setup_file(capsys, tmp_path):
    f = tmp_path / "bad.json"
    f.write_text('{"name": "x"}')
    code, _, err = run(capsys, "gearing", "--setup", str(f))
    assert code == 2 and "missing key" in err and err.count("\n") == 1


def test_module_entry_point_no_traceback(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "motodyn_core", "tyre", "130/90-16"],
                        capture_output=True, text=True)
    assert ok.returncode == 0 and json.loads(ok.stdout)["radius_mm"] == 320.2
    bad = subprocess.run([sys.executable, "-m", "motodyn_core", "tyre", "0/55-17"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and bad.stderr.count("\n") == 1


def test_csv_is_deterministic(capsys):
    _, a, _ = run(capsys, "turn", "--roll", "10:50:10", "--steer", "0.5:20:0.5")
    _, b, _ = run(capsys, "turn", "--roll", "10:50:10", "--steer", "0.5:20:0.5")
    assert a == b and "nan" not in a.lower().replace("variant", "")
    f = setup_to_json(ducati_848())
    assert json.loads(f)["name"] == "Ducati 848 (thesis)"
