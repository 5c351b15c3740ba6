"""``python -m motodyn_core``: the scriptable face of the core.

Subcommands print JSON or CSV on stdout. Bad input exits with status 2 and one
line on stderr, never a traceback. Column names and flags are a public
interface: extend, never rename.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import tables
from .braking import BrakeOptions, brake
from .errors import ValidationError
from .gearing import gearing_table
from .laptime import LapOptions, lap
from .presets import ducati_848
from .rectilinear import AccelerationOptions, compute_metrics, simulate
from .setup import RPM, Setup, setup_from_json, setup_to_json
from .turning import turn
from .tyre import parse_tyre_code
from . import tracks as _tracks
from . import sharp as _sharp
from . import stability as _stab
from . import whipple as _whipple


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, status 2
        raise ValidationError(f"{self.prog}: {message}")


def _load_setup(path: str | None) -> Setup:
    if path is None:
        return ducati_848()
    try:
        with open(path, "rb") as fh:
            raw = fh.read(1 << 20)
    except OSError as exc:
        raise ValidationError(f"cannot read setup file {path}: {exc.strerror}") from None
    try:
        return setup_from_json(raw)
    except ValidationError as exc:
        raise ValidationError(f"setup file {path}: {exc}") from None


def _float_list(text: str, name: str) -> np.ndarray:
    """``a,b,c`` or ``start:stop:step`` (stop included when on the grid)."""
    bad = ValidationError(f"--{name} {text!r}: expected numbers like 1,2,3 or 1:10:0.5")
    try:
        parts = [float(x) for x in text.split(":" if ":" in text else ",") if x.strip()]
    except ValueError:
        raise bad from None
    if ":" not in text:
        if not parts:
            raise bad
        return np.array(parts)
    if len(parts) != 3:
        raise bad
    start, stop, step = parts
    if not all(math.isfinite(x) for x in parts) or step <= 0 or stop < start:
        raise ValidationError(f"--{name} {text}: need start:stop:step with step > 0 and stop >= start")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > 100_000:
        raise ValidationError(f"--{name} {text}: {n} values; allowed at most 100000")
    return start + step * np.arange(n)


def _cmd_tyre(args) -> str:
    t = parse_tyre_code(args.code)
    return json.dumps({"code": args.code, **t.as_mm()}, indent=2)


def _cmd_setup(args) -> str:
    return setup_to_json(_load_setup(args.setup))


def _accel_options(args) -> AccelerationOptions:
    base = AccelerationOptions.all_off() if args.all_off else AccelerationOptions()
    changes = {"start_gear": args.gear, "duration": args.duration, "time_step": args.time_step}
    for flag, field in (("shift", "shifting"), ("traction", "traction_limit"),
                        ("wheelie_limit", "wheelie_limit"), ("rev_limiter", "rev_limiter"),
                        ("clutch", "clutch_launch"), ("losses", "driveline_losses"),
                        ("consistent_loads", "consistent_loads")):
        val = getattr(args, flag)
        if val is not None:
            changes[field] = val
    if args.shift_rpm is not None:
        changes["shift_speed"] = args.shift_rpm * RPM
        changes.setdefault("shifting", True)
    if args.launch_rpm is not None:
        changes["launch_speed"] = args.launch_rpm * RPM
        changes.setdefault("clutch_launch", True)
    if args.mu is not None:
        changes["friction_coefficient"] = args.mu
    if args.shift_time is not None:
        changes["shift_time"] = args.shift_time
    return dataclasses.replace(base, **changes)


def _cmd_accel(args) -> str:
    setup = _load_setup(args.setup)
    opts = _accel_options(args)
    run = simulate(setup, args.variant, gear=args.gear, options=opts)
    if args.metrics:
        rec = {"variant": run.variant, "setup": run.setup_name, "gear": args.gear,
               **tables.metrics_record(compute_metrics(run))}
        return json.dumps(rec, indent=2)
    return tables.to_csv(tables.acceleration_columns(run)).rstrip("\n")


def _cmd_gearing(args) -> str:
    setup = _load_setup(args.setup)
    return tables.to_csv(tables.gearing_columns(gearing_table(setup))).rstrip("\n")


def _cmd_turn(args) -> str:
    setup = _load_setup(args.setup)
    roll = np.radians(_float_list(args.roll, "roll"))
    steer = np.radians(_float_list(args.steer, "steer"))
    if roll.size * steer.size > 1_000_000:
        raise ValidationError(f"{roll.size * steer.size} points requested; allowed at most 1000000")
    res = turn(setup, roll[:, None], steer[None, :], args.variant)
    return tables.to_csv(tables.turning_columns(res)).rstrip("\n")


def _track_row(track, info=None) -> dict:
    corners = _tracks.find_corners(track)
    min_radius = 1.0 / float(np.abs(track.curvature).max())
    row = {"id": track.name, "name": info.name if info else track.name, "line": track.line,
           "length_m": round(track.length, 1), "stations": track.n, "step_m": round(track.step, 6),
           "direction": track.direction, "min_radius_m": round(min_radius, 1),
           "corners_found": int(corners.apex.size), "widths": track.width_left is not None}
    if info is not None:
        row.update({"source_length_m": info.source_length if track.line == "centre" else None,
                    "published_length_m": info.published_length,
                    "published_corners": info.published_corners, "layout": info.layout})
    row["source"] = track.source
    return row


def _cmd_tracks(args) -> str:
    if args.file is not None:
        try:
            with open(args.file, "rb") as fh:
                raw = fh.read(_tracks.MAX_CSV_BYTES + 1)
        except OSError as exc:
            raise ValidationError(f"cannot read track file {args.file}: {exc.strerror}") from None
        try:
            track = _tracks.track_from_csv(raw, name=Path(args.file).stem)
        except ValidationError as exc:
            raise ValidationError(f"{args.file}: {exc}") from None
        return json.dumps([_track_row(track)], indent=2)
    rows = [_track_row(_tracks.load_track(info.id, line), info)
            for info in _tracks.list_tracks() for line in ("centre", "race")]
    return json.dumps(rows, indent=2)


#: Machines of the stability models: the motorcycle built from the setup (Sharp 1971) and the
#: Whipple-Carvallo benchmark bicycle (Meijaard et al. 2007), which has no setup.
STABILITY_PRESETS = ("ducati-848", "benchmark-bicycle")
#: Most speeds one stability call prints (8 rows each for the motorcycle).
_MAX_SPEEDS = 20_000
#: Most samples of one response.
_MAX_SAMPLES = 1_000_000


def _stability_machine(args):
    """("motorcycle" or "bicycle", model parameters, a name for the output)."""
    if args.preset == "benchmark-bicycle":
        return "bicycle", _whipple.BENCHMARK, "benchmark bicycle (Meijaard et al. 2007)"
    setup = _load_setup(args.setup)
    try:
        return "motorcycle", _sharp.from_setup(setup), setup.name
    except ValidationError as exc:
        raise ValidationError(f"setup {setup.name!r} cannot be used by the motorcycle model: "
                              f"{exc}") from None


def _stability_speeds(args, kind: str) -> np.ndarray:
    if args.speeds is None:
        if not args.critical:
            raise ValidationError("stability: --speeds START:STOP:STEP is required (or --critical)")
        return np.linspace(0.5, 100.0, 400) if kind == "motorcycle" else np.linspace(0.0, 10.0, 401)
    speeds = _float_list(args.speeds, "speeds")
    if speeds.size > _MAX_SPEEDS:
        raise ValidationError(f"--speeds {args.speeds}: {speeds.size} speeds; allowed at most {_MAX_SPEEDS}")
    return speeds


def _cmd_stability(args) -> str:
    kind, params, name = _stability_machine(args)
    speeds = _stability_speeds(args, kind)
    model = _sharp if kind == "motorcycle" else _whipple
    modes = model.modes(params, speeds)
    if not args.critical:
        return tables.to_csv(tables.stability_columns(modes)).rstrip("\n")
    lo, hi = float(speeds.min()), float(speeds.max())
    if not hi > lo:
        raise ValidationError(f"--speeds {args.speeds}: --critical needs a range, START < STOP")
    if kind == "motorcycle":
        c = _sharp.critical_speeds(params, lo, hi, grid=int(min(max(speeds.size - 1, 100), 10**5)))
        crit, extra = {"weave": c.weave, "capsize": c.capsize, "wobble": c.wobble}, {}
    else:
        c = _whipple.critical_speeds(params, hi, grid=max(2000, speeds.size))

        def inside(v):
            return v if v is not None and v >= lo else None

        crit = {"weave": inside(c.weave), "capsize": inside(c.capsize), "wobble": None}
        extra = {"weave_birth_speed_ms": inside(c.weave_birth)}
    rec = {"machine": kind, "setup": name, **tables.stability_record(modes, crit), **extra}
    return json.dumps(rec, indent=2)


def _cmd_response(args) -> str:
    kind, params, _ = _stability_machine(args)
    time = _stab.time_grid(args.time, args.time_step)
    if time.size > _MAX_SAMPLES:
        raise ValidationError(f"--time {args.time} / --time-step {args.time_step}: {time.size} samples; "
                              f"allowed at most {_MAX_SAMPLES}")
    torque = _stab.pulse(time, args.torque, args.duration, start=args.start)
    model = _sharp if kind == "motorcycle" else _whipple
    res = model.steer_torque_response(params, args.speed, torque, time)
    return tables.to_csv(tables.response_columns(res)).rstrip("\n")


def _machine_flags(p) -> None:
    m = p.add_mutually_exclusive_group()
    m.add_argument("--setup", metavar="FILE", help="the motorcycle of a setup file (Sharp 1971 model)")
    m.add_argument("--preset", choices=STABILITY_PRESETS, default="ducati-848",
                   help="ducati-848 (the motorcycle, default) or benchmark-bicycle (Whipple model)")


def _cmd_brake(args) -> str:
    setup = _load_setup(args.setup)
    for name, val, lo in (("--from-kmh", args.from_kmh, 2.0), ("--to-kmh", args.to_kmh, 0.0)):
        if not (math.isfinite(val) and lo <= val <= 540.0):
            raise ValidationError(f"{name} {val:g}: allowed {lo:g} to 540 km/h")
    if args.to_kmh >= args.from_kmh:
        raise ValidationError(f"--to-kmh {args.to_kmh:g} must be below --from-kmh {args.from_kmh:g}")
    opts = BrakeOptions(friction_coefficient=1.2 if args.mu is None else args.mu,
                        engine_braking=args.engine_braking, time_step=args.time_step)
    run = brake(setup, args.from_kmh * tables.KMH, args.to_kmh * tables.KMH, args.front_only, opts)
    if args.summary:
        return json.dumps({"setup": run.setup_name, "from_kmh": args.from_kmh, "to_kmh": args.to_kmh,
                           "front_only": run.front_only, "distance_m": run.total_distance,
                           "time_s": run.total_time, "limited_by": run.limited_by,
                           "deceleration_ms2": float(run.deceleration[0]),
                           "friction_coefficient": opts.friction_coefficient,
                           "engine_braking": opts.engine_braking}, indent=2)
    return tables.to_csv(tables.brake_columns(run)).rstrip("\n")


def _lap_track(args):
    path = Path(args.track)
    if path.suffix.lower() == ".csv" or path.is_file():
        try:
            with open(path, "rb") as fh:
                raw = fh.read(_tracks.MAX_CSV_BYTES + 1)
        except OSError as exc:
            raise ValidationError(f"cannot read track file {args.track}: {exc.strerror}") from None
        try:
            return _tracks.track_from_csv(raw, name=path.stem, step=args.step_m)
        except ValidationError as exc:
            raise ValidationError(f"{args.track}: {exc}") from None
    return _tracks.load_track(args.track, args.line, args.step_m)


def _cmd_lap(args) -> str:
    setup = _load_setup(args.setup)
    track = _lap_track(args)
    changes = {}
    if args.mu is not None:
        changes["friction_coefficient"] = args.mu
    if args.lean_limit_deg is not None:
        if not (math.isfinite(args.lean_limit_deg) and 5.0 <= args.lean_limit_deg <= 70.0):
            raise ValidationError(f"--lean-limit-deg {args.lean_limit_deg:g}: allowed 5 to 70 deg")
        changes["lean_limit"] = math.radians(args.lean_limit_deg)
    res = lap(setup, track, LapOptions(**changes))
    if args.summary:
        return json.dumps({"setup": res.setup_name, "track": track.name, "line": track.line,
                           "lap_time_s": res.lap_time, "sector_times_s": res.sector_times.tolist(),
                           "top_speed_kmh": res.top_speed / tables.KMH,
                           "min_speed_kmh": res.min_speed / tables.KMH, "track_length_m": res.length,
                           "step_m": res.step, "converged": res.converged, "iterations": res.iterations},
                          indent=2)
    return tables.to_csv(tables.lap_columns(res)).rstrip("\n")


def _bool_flag(p, name: str, dest: str, help_on: str) -> None:
    p.add_argument(f"--{name}", dest=dest, action="store_true", default=None, help=help_on)
    p.add_argument(f"--no-{name}", dest=dest, action="store_false", default=None)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m motodyn_core",
                description="Motorcycle models of the thesis, as published and corrected.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    t = sub.add_parser("tyre", help="tyre dimensions from a size code (JSON)")
    t.add_argument("code", help="e.g. 180/55-17 or '180/55 ZR17'")
    t.set_defaults(func=_cmd_tyre)

    s = sub.add_parser("setup", help="print a setup as JSON (the Ducati 848 by default)")
    s.add_argument("--setup", metavar="FILE")
    s.set_defaults(func=_cmd_setup)

    a = sub.add_parser("accel", help="acceleration run as CSV (or --metrics JSON)")
    a.add_argument("--gear", type=int, default=1, help="gear (published) or start gear (corrected)")
    a.add_argument("--variant", choices=["published", "corrected"], default="corrected")
    a.add_argument("--setup", metavar="FILE")
    a.add_argument("--metrics", action="store_true", help="print metrics as JSON instead")
    a.add_argument("--duration", type=float, default=30.0, help="simulated time [s]")
    a.add_argument("--time-step", type=float, default=0.01, help="output interval [s]")
    a.add_argument("--all-off", action="store_true", help="corrected model with every extension off")
    _bool_flag(a, "shift", "shift", "shift up through the gears")
    a.add_argument("--shift-rpm", type=float, help="shift at this engine speed (default: best thrust)")
    a.add_argument("--shift-time", type=float, help="zero-thrust time per shift [s]")
    _bool_flag(a, "traction", "traction", "limit thrust to mu times the rear load")
    a.add_argument("--mu", type=float, help="tyre-road friction coefficient")
    _bool_flag(a, "wheelie-limit", "wheelie_limit", "trim thrust so the front load stays >= 0")
    _bool_flag(a, "rev-limiter", "rev_limiter", "cut power at the rev limit")
    _bool_flag(a, "clutch", "clutch", "clutch-slip launch at --launch-rpm")
    a.add_argument("--launch-rpm", type=float, help="engine speed held while the clutch slips")
    _bool_flag(a, "losses", "losses", "driveline efficiency of the setup")
    _bool_flag(a, "consistent-loads", "consistent_loads", "front load with f_w h, not Table 4's 0.01 h")
    a.set_defaults(func=_cmd_accel)

    g = sub.add_parser("gearing", help="per-gear table as CSV")
    g.add_argument("--setup", metavar="FILE")
    g.set_defaults(func=_cmd_gearing)

    r = sub.add_parser("turn", help="steady turning over roll x steer as CSV")
    r.add_argument("--roll", required=True, help="roll angles [deg]: 30 or 20,30 or 10:40:5")
    r.add_argument("--steer", required=True, help="steering angles [deg]: list or start:stop:step")
    r.add_argument("--variant", choices=["published", "corrected"], default="corrected")
    r.add_argument("--setup", metavar="FILE")
    r.set_defaults(func=_cmd_turn)

    k = sub.add_parser("tracks", help="shipped circuits (or --file, a user's CSV) as JSON")
    k.add_argument("--file", metavar="FILE", help="validate a track CSV (x_m, y_m), print its summary")
    k.set_defaults(func=_cmd_tracks)

    st = sub.add_parser("stability", help="eigenvalues and modes against speed as CSV (or --critical JSON)")
    st.add_argument("--speeds", metavar="START:STOP:STEP",
                    help="forward speeds [m/s]: list or start:stop:step")
    st.add_argument("--critical", action="store_true",
                    help="weave, capsize and wobble speeds in the --speeds range as JSON")
    _machine_flags(st)
    st.set_defaults(func=_cmd_stability)

    rs = sub.add_parser("response", help="response to a steering-torque pulse as CSV")
    rs.add_argument("--speed", type=float, required=True, help="forward speed [m/s]")
    rs.add_argument("--torque", type=float, required=True,
                    help="pulse amplitude, positive turns the bar right [N m]")
    rs.add_argument("--duration", type=float, required=True, help="pulse duration [s]")
    rs.add_argument("--start", type=float, default=0.0, help="pulse start [s]")
    rs.add_argument("--time", type=float, default=5.0, help="simulated time [s]")
    rs.add_argument("--time-step", type=float, default=0.001, help="output interval [s]")
    _machine_flags(rs)
    rs.set_defaults(func=_cmd_response)

    b = sub.add_parser("brake", help="straight-line braking as CSV (or --summary JSON)")
    b.add_argument("--from-kmh", type=float, required=True, help="speed at the start [km/h]")
    b.add_argument("--to-kmh", type=float, default=0.0, help="speed at the end [km/h]")
    b.add_argument("--front-only", action="store_true", help="front brake alone")
    b.add_argument("--mu", type=float, help="tyre-road friction coefficient (default 1.2)")
    b.add_argument("--engine-braking", action="store_true", help="add the engine's drag torque")
    b.add_argument("--time-step", type=float, default=0.01, help="output interval [s]")
    b.add_argument("--setup", metavar="FILE")
    b.add_argument("--summary", action="store_true", help="print distance, time and limit as JSON")
    b.set_defaults(func=_cmd_brake)

    q = sub.add_parser("lap", help="quasi-steady lap as CSV against distance (or --summary JSON)")
    q.add_argument("--track", required=True, help="shipped circuit (see 'tracks') or a CSV file (x_m, y_m)")
    q.add_argument("--line", choices=["centre", "race"], default="centre", help="shipped circuits only")
    q.add_argument("--step-m", type=float, default=1.0, help="station spacing [m]")
    q.add_argument("--mu", type=float, help="tyre-road friction coefficient (default 1.2)")
    q.add_argument("--lean-limit-deg", type=float, help="largest roll of the motorcycle [deg] (default 56)")
    q.add_argument("--setup", metavar="FILE")
    q.add_argument("--summary", action="store_true", help="print lap and sector times as JSON")
    q.set_defaults(func=_cmd_lap)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        args = build_parser().parse_args(argv)
        out = args.func(args)
    except ValidationError as exc:
        print(f"error: {exc}".replace("\n", " "), file=sys.stderr)
        return 2
    sys.stdout.write(out + "\n")
    return 0
