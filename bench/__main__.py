"""``python -m bench``: every performance figure of issue 7, with its target and PASS or FAIL.

Figures are medians over repeats, and the speed-ups and page latencies are ratios measured side
by side in the same run, because this 2-core machine is shared and noisy. Exit status 1 if any
target fails. ``--quick`` uses fewer repeats; ``--no-browser`` leaves out the page latencies
and the cold start.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

from motodyn_core import ducati_848
from motodyn_core.rectilinear import AccelerationOptions, simulate_corrected, simulate_corrected_batch, \
    simulate_published
from motodyn_core.turning import turn_corrected, turn_published, turn_reference

RESULTS: list[tuple[str, str, str, bool]] = []


def median_time(fn, repeats: int) -> float:
    fn()  # warm caches and imports
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def record(name: str, value: str, target: str, ok: bool) -> None:
    RESULTS.append((name, value, target, ok))
    print(f"{'PASS' if ok else 'FAIL'}  {name:<58} {value:>16}   target {target}", flush=True)


def bench_turning(repeats: int) -> None:
    s = ducati_848()
    roll = np.radians(np.linspace(5, 60, 100))[:, None]
    steer = np.radians(np.linspace(0.5, 25, 100))[None, :]
    grid = median_time(lambda: turn_corrected(s, roll, steer), repeats)
    rng = np.random.default_rng(0)
    pts = list(zip(rng.choice(roll.ravel(), 60), rng.choice(steer.ravel(), 60)))
    t0 = time.perf_counter()
    for r, d in pts:
        turn_reference(s, r, d)
    per_point = (time.perf_counter() - t0) / len(pts)
    loop = per_point * roll.size * steer.size
    record("steady turning, corrected: 100 x 100 grid", f"{grid * 1e3:.1f} ms", "< 50 ms", grid < 0.05)
    record("  speed-up over a per-point scipy.optimize.root loop", f"{loop / grid:.0f}x", ">= 100x",
           loop / grid >= 100)
    big_r = np.radians(np.linspace(1, 80, 1000))[:, None]
    big_d = np.radians(np.linspace(0.1, 30, 1000))[None, :]
    pub = median_time(lambda: turn_published(s, big_r, big_d), max(3, repeats // 3))
    record("steady turning, published: 10^6 points", f"{pub * 1e3:.0f} ms", "< 500 ms", pub < 0.5)


def bench_acceleration(repeats: int) -> None:
    s = ducati_848()
    pub = median_time(lambda: simulate_published(s, 4), repeats)
    record("acceleration, published: one 30 s run", f"{pub * 1e3:.1f} ms", "< 30 ms", pub < 0.03)
    cor = median_time(lambda: simulate_corrected(s), repeats)
    record("acceleration, corrected: six gears with shifts", f"{cor * 1e3:.1f} ms", "< 50 ms", cor < 0.05)
    fronts, rears = np.arange(13, 18)[:, None], np.arange(36, 49)[None, :]
    grid = median_time(lambda: simulate_corrected_batch(s, fronts, rears, AccelerationOptions()),
                       max(3, repeats // 3))
    record("acceleration: 5 x 13 sprocket grid scored by 0-200 km/h", f"{grid * 1e3:.0f} ms", "< 500 ms",
           grid < 0.5)


def bench_stability(repeats: int) -> None:
    from motodyn_core import sharp
    from motodyn_core import stability as stab

    p = sharp.from_setup(ducati_848())
    speeds = np.linspace(0.5, 100.0, 1000)
    eig = median_time(lambda: sharp.modes(p, speeds), repeats)
    record("stability: 1000 speeds of the motorcycle, eigenvalues and modes", f"{eig * 1e3:.1f} ms", "< 20 ms",
           eig < 0.02)
    t = stab.time_grid(5.0, 0.001)
    torque = stab.pulse(t, 10.0, 0.2)
    resp = median_time(lambda: sharp.steer_torque_response(p, 20.0, torque, t), repeats)
    record("stability: one 5 s steer-torque response at 1 kHz output", f"{resp * 1e3:.1f} ms", "< 10 ms",
           resp < 0.01)
def bench_laptime(repeats: int) -> None:
    from motodyn_core.laptime import lap, lap_times_for_sprockets
    from motodyn_core.tracks import load_track

    s = ducati_848()
    track = load_track("sepang", "centre", step=1.0)      # 5538 m, 1 m stations
    one = median_time(lambda: lap(s, track), repeats)
    record(f"lap time: one lap of Sepang ({track.length / 1e3:.1f} km, 1 m stations)", f"{one * 1e3:.0f} ms",
           "< 100 ms", one < 0.1)
    fronts, rears = np.arange(13, 18), np.arange(36, 49)
    grid = median_time(lambda: lap_times_for_sprockets(s, track, fronts, rears), max(3, repeats // 5))
    record("lap time: 5 x 13 sprocket grid on Sepang, batched", f"{grid:.2f} s", "< 2 s", grid < 2.0)


def bench_import(repeats: int) -> None:
    code = "import time; t = time.perf_counter(); import motodyn_core; print(time.perf_counter() - t)"
    times = [float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                  check=True).stdout) for _ in range(repeats)]
    t = statistics.median(times)
    record("import motodyn_core (fresh interpreter)", f"{t * 1e3:.0f} ms", "< 300 ms", t < 0.3)


def bench_browser(presses: int) -> None:
    from playwright.sync_api import sync_playwright

    from bench.latency import cold_start, settle_latencies

    with sync_playwright() as p:
        start = cold_start(p)
        record("cold start: streamlit run to first page rendered", f"{start:.1f} s", "reported", True)
        base, sliders = settle_latencies(p, presses)
        record("baseline page (slider + text): press to page at rest", f"{base * 1e3:.0f} ms", "reference", True)
        for (page, label), lat in sliders.items():
            record(f"{page}: {label[:38]} / baseline", f"{lat / base:.2f} ({lat * 1e3:.0f} ms)", "<= 2.5",
                   lat / base <= 2.5)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--no-browser", action="store_true", help="skip page latencies and cold start")
    args = ap.parse_args(argv)
    repeats = 5 if args.quick else 15
    print(f"motodyn benchmarks on {sys.platform}, Python {sys.version.split()[0]}, numpy {np.__version__}; "
          "medians over repeats")
    bench_turning(repeats)
    bench_acceleration(repeats)
    bench_stability(repeats)
    bench_laptime(repeats)
    bench_import(3 if args.quick else 7)
    if not args.no_browser:
        bench_browser(4 if args.quick else 12)
    failed = [r for r in RESULTS if not r[3]]
    print(f"{len(RESULTS) - len(failed)} passed, {len(failed)} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
