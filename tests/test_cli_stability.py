"""``python -m motodyn_core stability`` and ``response``: a public interface (issue 12)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from motodyn_core import ducati_848, setup_to_json, sharp, whipple
from motodyn_core import stability as stab
from tests.test_cli import rows, run

# Meijaard et al. 2007, Table 2: weave (re, im), capsize, castering at v = 1, 5, 10 m/s.
TABLE2 = {1: (3.52696170990070, 0.80774027519930, -3.13423125066578, -7.11008014637442),
          5: (-0.77534188219585, 4.46486771378823, -0.32286642900409, -14.07838969279822),
          10: (-3.72016840437287, 10.90681139476287, 0.16105338653172, -24.62459635017404)}


def test_bicycle_eigenvalues_are_table_2(capsys):
    code, out, _ = run(capsys, "stability", "--speeds", "0:10:1", "--preset", "benchmark-bicycle")
    r = rows(out)
    assert code == 0 and len(r) == 11 * 4
    assert list(r[0])[:6] == ["speed_ms", "mode", "real_1s", "imag_rads", "frequency_hz", "damping_ratio"]
    for v, (wr, wi, cap, cas) in TABLE2.items():
        at = {(x["mode"], float(x["imag_rads"]) > 0): x for x in r if float(x["speed_ms"]) == v}
        weave = at[("weave", True)]
        assert float(weave["real_1s"]) == pytest.approx(wr, abs=1e-10)
        assert float(weave["imag_rads"]) == pytest.approx(wi, abs=1e-10)
        assert float(weave["frequency_hz"]) == pytest.approx(wi / (2 * math.pi), abs=1e-10)
        assert float(weave["damping_ratio"]) == pytest.approx(-wr / math.hypot(wr, wi), abs=1e-10)
        assert float(at[("capsize", False)]["real_1s"]) == pytest.approx(cap, abs=1e-10)
        assert float(at[("castering", False)]["real_1s"]) == pytest.approx(cas, abs=1e-10)
        assert float(at[("weave", True)]["speed_kmh"]) == pytest.approx(v * 3.6)
    at0 = sorted(float(x["real_1s"]) for x in r if float(x["speed_ms"]) == 0)
    assert at0 == pytest.approx([-5.53094371765393, -3.13164324790656, 3.13164324790656, 5.53094371765393],
                                abs=1e-10)


def test_motorcycle_rows_are_the_core_modes(capsys):
    code, out, _ = run(capsys, "stability", "--speeds", "2:40:2")
    r = rows(out)
    speeds = np.arange(2.0, 40.1, 2.0)
    ref = sharp.modes(sharp.from_setup(ducati_848()), speeds)
    assert code == 0 and len(r) == speeds.size * 8
    assert np.allclose([float(x["real_1s"]) for x in r], ref.eigenvalues.real.ravel(), rtol=1e-11, atol=1e-9)
    assert np.allclose([float(x["imag_rads"]) for x in r], ref.eigenvalues.imag.ravel(), rtol=1e-11, atol=1e-9)
    assert [x["mode"] for x in r] == ref.labels.ravel().tolist()
    wobble = [x for x in r if x["mode"] == "wobble"]
    assert len(wobble) == 2 * speeds.size            # a pair at every speed
    assert all(6.0 < float(x["frequency_hz"]) < 10.0 for x in wobble)


def test_motorcycle_critical_speeds(capsys):
    code, out, _ = run(capsys, "stability", "--critical")
    d = json.loads(out)
    ref = sharp.critical_speeds(sharp.from_setup(ducati_848()), 0.5, 100.0)
    assert code == 0 and d["machine"] == "motorcycle"
    assert d["weave_speed_ms"] == pytest.approx(ref.weave, abs=1e-8)
    assert d["capsize_speed_ms"] == pytest.approx(ref.capsize, abs=1e-8)
    assert d["wobble_speed_ms"] == pytest.approx(ref.wobble, abs=1e-8)
    # Sharp's standard machine: weave stable from about 6 m/s, capsize divergent from about 10
    assert 5.0 < d["weave_speed_ms"] < 7.0 and 9.0 < d["capsize_speed_ms"] < 11.0
    assert d["weave_speed_kmh"] == pytest.approx(d["weave_speed_ms"] * 3.6)
    # the weave loses damping again at high speed, the wobble goes unstable within the range
    assert 0 < d["weave_least_damping_ratio"] < d["weave_best_damping_ratio"]
    assert d["weave_least_damping_speed_kmh"] > d["weave_best_damping_speed_kmh"]
    assert d["wobble_least_damping_ratio"] < 0


def test_critical_range_gives_null(capsys):
    code, out, _ = run(capsys, "stability", "--critical", "--speeds", "0.5:8:0.1")
    d = json.loads(out)
    assert code == 0 and d["capsize_speed_ms"] is None and d["wobble_speed_ms"] is None
    assert 5.0 < d["weave_speed_ms"] < 7.0 and d["range_max_speed_ms"] == pytest.approx(8.0)


def test_bicycle_critical_speeds(capsys):
    code, out, _ = run(capsys, "stability", "--critical", "--preset", "benchmark-bicycle")
    d = json.loads(out)
    assert code == 0 and d["machine"] == "bicycle"
    assert d["weave_speed_ms"] == pytest.approx(4.29238253634111, abs=1e-10)
    assert d["capsize_speed_ms"] == pytest.approx(6.02426201538837, abs=1e-10)
    assert d["weave_birth_speed_ms"] == pytest.approx(0.68428307889246, abs=1e-8)
    assert d["wobble_speed_ms"] is None and d["wobble_least_damping_ratio"] is None
    code, out, _ = run(capsys, "stability", "--critical", "--speeds", "5:10:0.5", "--preset", "benchmark-bicycle")
    d = json.loads(out)
    assert d["weave_speed_ms"] is None and d["capsize_speed_ms"] == pytest.approx(6.02426201538837, abs=1e-10)


def test_setup_file_steering_damper_raises_wobble_speed(capsys, tmp_path):
    d = json.loads(setup_to_json(ducati_848()))
    d["chassis"]["steering_damping"] = 2.0 * d["chassis"]["steering_damping"]
    f = tmp_path / "damped.json"
    f.write_text(json.dumps(d))
    _, base, _ = run(capsys, "stability", "--critical")
    code, out, _ = run(capsys, "stability", "--critical", "--setup", str(f))
    damped, base = json.loads(out), json.loads(base)
    assert code == 0 and base["wobble_speed_ms"] < 60.0
    assert damped["wobble_speed_ms"] is None          # stable up to 100 m/s
    assert damped["wobble_least_damping_ratio"] > base["wobble_least_damping_ratio"] + 0.02


def test_response_columns_and_countersteering(capsys):
    code, out, _ = run(capsys, "response", "--speed", "20", "--torque", "10", "--duration", "0.2")
    r = rows(out)
    assert code == 0 and len(r) == 5001
    assert list(r[0])[:7] == ["time_s", "roll_deg", "steer_deg", "yaw_rate_rads", "lateral_m", "x_m", "y_m"]
    t = stab.time_grid(5.0, 0.001)
    ref = sharp.steer_torque_response(sharp.from_setup(ducati_848()), 20.0, stab.pulse(t, 10.0, 0.2), t)
    col = {k: np.array([float(x[k]) for x in r]) for k in r[0]}
    assert np.allclose(col["roll_deg"], np.degrees(ref.roll), rtol=1e-10, atol=1e-12)
    assert np.allclose(col["y_m"], ref.y, rtol=1e-10, atol=1e-12)
    assert np.array_equal(col["lateral_m"], col["y_m"])
    assert col["x_m"][-1] == pytest.approx(100.0)
    # a torque to the right steers right first, then leans and turns the machine left
    assert col["steer_deg"][:100].max() > 0.1 and col["roll_deg"][500] < -1.0 and col["y_m"][-1] < -1.0


def test_response_of_the_bicycle(capsys):
    code, out, _ = run(capsys, "response", "--speed", "5", "--torque", "1", "--duration", "0.1", "--time", "2",
                       "--time-step", "0.01", "--preset", "benchmark-bicycle")
    r = rows(out)
    t = stab.time_grid(2.0, 0.01)
    ref = whipple.steer_torque_response(whipple.BENCHMARK, 5.0, stab.pulse(t, 1.0, 0.1), t)
    assert code == 0 and len(r) == 201
    assert np.allclose([float(x["steer_deg"]) for x in r], np.degrees(ref.steer), rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("argv, words", [
    (["stability", "--speeds", "0:2:1"], "speed"),
    (["stability", "--speeds=-1:2:1", "--preset", "benchmark-bicycle"], "speed"),
    (["stability", "--speeds", "1,nan"], "speed"),
    (["stability", "--speeds", "1,inf", "--preset", "benchmark-bicycle"], "speed"),
    (["stability"], "--speeds"),
    (["stability", "--speeds", "1:2:1", "--preset", "vespa"], "invalid choice"),
    (["stability", "--speeds", "0:10000:0.1"], "at most"),
    (["stability", "--critical", "--speeds", "3"], "range"),
    (["response", "--speed", "0", "--torque", "1", "--duration", "0.1"], "speed"),
    (["response", "--speed", "nan", "--torque", "1", "--duration", "0.1"], "speed"),
    (["response", "--speed", "10", "--torque", "inf", "--duration", "0.1"], "amplitude"),
    (["response", "--speed", "10", "--torque", "1", "--duration=-1"], "duration"),
    (["response", "--speed", "10", "--torque", "1", "--duration", "1", "--time", "2000"], "at most"),
])
def test_bad_input_exit_2_one_line(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "" and err.count("\n") == 1 and words in err


def test_setup_the_model_cannot_use(capsys, tmp_path):
    d = json.loads(setup_to_json(ducati_848()))
    d["chassis"]["front_relaxation_length"] = 0.0
    f = tmp_path / "rigid.json"
    f.write_text(json.dumps(d))
    code, out, err = run(capsys, "stability", "--speeds", "1:2:1", "--setup", str(f))
    assert code == 2 and out == "" and "front_relaxation_length" in err and err.count("\n") == 1


def test_real_process():
    ok = subprocess.run([sys.executable, "-m", "motodyn_core", "stability", "--critical", "--preset",
                         "benchmark-bicycle"], capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and json.loads(ok.stdout)["capsize_speed_ms"] == pytest.approx(6.024262015388, abs=1e-9)
    bad = subprocess.run([sys.executable, "-m", "motodyn_core", "response", "--speed", "0", "--torque", "1",
                          "--duration", "1"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr and bad.stderr.count("\n") == 1
