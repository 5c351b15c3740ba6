"""Results as named columns with units in their names: the one edge shared by CLI and UI.

Column names are a public interface (``python -m motodyn_core``, CSV downloads):
extend them, never rename or drop one.
"""

from __future__ import annotations

import math

import numpy as np

from .gearing import GearingTable
from .rectilinear import AccelerationRun, Metrics
from .turning import TurningResult
from .units import KMH, RPM

__all__ = ["acceleration_columns", "turning_columns", "gearing_columns", "metrics_record",
           "stability_columns", "stability_record", "response_columns", "mode_shape_columns", "lap_columns",
           "brake_columns",
           "to_csv", "KMH"]


def acceleration_columns(run: AccelerationRun) -> dict:
    """Time series of a run, the graphic.m outputs first.

    Parameters
    ----------
    run : AccelerationRun
    """
    return {
        "time_s": run.time,
        "speed_kmh": run.speed / KMH,
        "acceleration_ms2": run.acceleration,
        "drag_N": run.drag,
        "engine_force_N": run.engine_force,
        "front_load_N": run.front_load,
        "rear_load_N": run.rear_load,
        "gear": run.gear,
        "engine_rpm": run.engine_speed / RPM,
        "speed_ms": run.speed,
        "rolling_resistance_N": run.rolling_resistance,
        "limit": run.limit,
    }


def turning_columns(res: TurningResult) -> dict:
    """One row per (roll, steer) point, flattened in C order.

    Parameters
    ----------
    res : TurningResult
    """
    deg = 180.0 / math.pi

    def flat(x):
        return np.ravel(np.asarray(x))

    cols = {
        "roll_deg": flat(res.roll) * deg,
        "steer_deg": flat(res.steer) * deg,
        "speed_ms": flat(res.speed),
        "radius_m": flat(res.radius),
        "yaw_rate_rads": flat(res.yaw_rate),
        "front_load_N": flat(res.front_load),
        "rear_load_N": flat(res.rear_load),
        "front_lateral_N": flat(res.front_lateral),
        "rear_lateral_N": flat(res.rear_lateral),
        "thrust_N": flat(res.thrust),
        "torque_Nm": flat(res.torque),
        "valid": flat(res.valid),
        "reason": flat(res.reason),
        "variant": np.full(flat(res.roll).shape, res.variant),
        "speed_kmh": flat(res.speed) / KMH,
        "front_sideslip_deg": flat(res.front_sideslip) * deg,
        "rear_sideslip_deg": flat(res.rear_sideslip) * deg,
        "kinematic_steer_deg": flat(res.kinematic_steer) * deg,
        "effective_steer_deg": flat(res.effective_steer) * deg,
        "drag_N": flat(res.drag),
        "normal_trail_m": flat(res.normal_trail),
        "front_camber_deg": flat(res.front_camber) * deg,
        "torque_tyre_Nm": flat(res.torque_tyre),
        "torque_gyro_Nm": flat(res.torque_gyro),
        "torque_weight_Nm": flat(res.torque_weight),
        "torque_centrifugal_Nm": flat(res.torque_centrifugal),
    }
    return cols


def gearing_columns(table: GearingTable) -> dict:
    """The per-gear table.

    Parameters
    ----------
    table : GearingTable
    """
    return {
        "gear": table.gear,
        "gear_ratio": table.gear_ratio,
        "overall_ratio": table.overall_ratio,
        "speed_kmh_at_10000_rpm": table.speed_at_10000_rpm / KMH,
        "speed_kmh_at_rev_limit": table.speed_at_rev_limit / KMH,
        "top_speed_kmh": table.top_speed / KMH,
        "rev_limited": table.rev_limited,
        "shift_speed_kmh": table.shift_speed / KMH,
        "rpm_after_shift": table.engine_speed_after_shift / RPM,
        "rpm_drop": table.engine_speed_drop / RPM,
    }


def metrics_record(m: Metrics) -> dict:
    """Metrics in display units; None where a figure was not reached.

    Parameters
    ----------
    m : Metrics
    """
    def kmh(x):
        return None if x is None else x / KMH

    return {
        "top_speed_kmh": m.top_speed / KMH,
        "top_speed_gear": m.top_speed_gear,
        "top_speed_rpm": m.top_speed_engine_speed / RPM,
        "top_speed_limit": m.top_speed_limit,
        "max_speed_kmh": m.max_speed / KMH,
        "time_0_100_s": m.time_0_100,
        "time_0_200_s": m.time_0_200,
        "eighth_mile_s": m.time_eighth_mile,
        "eighth_mile_trap_kmh": kmh(m.trap_speed_eighth_mile),
        "quarter_mile_s": m.time_quarter_mile,
        "quarter_mile_trap_kmh": kmh(m.trap_speed_quarter_mile),
        "wheelie_time_s": m.wheelie_time,
    }


def stability_columns(modes) -> dict:
    """One row per speed and eigenvalue, speeds ascending, each speed's eigenvalues as sorted.

    Parameters
    ----------
    modes : motodyn_core.stability.Modes
        Labelled modes of a model (:func:`motodyn_core.sharp.modes`,
        :func:`motodyn_core.whipple.modes`).
    """
    w = np.asarray(modes.eigenvalues)
    n, k = w.shape
    speed = np.repeat(np.asarray(modes.speeds, dtype=float), k)
    return {
        "speed_ms": speed,
        "mode": np.ravel(modes.labels),
        "real_1s": w.real.ravel(),
        "imag_rads": w.imag.ravel(),
        "frequency_hz": np.ravel(modes.frequency_hz),
        "damping_ratio": np.ravel(modes.damping_ratio),
        "speed_kmh": speed / KMH,
    }


def _least_damping(modes, name: str, *, after_best: bool) -> tuple:
    """(least damping ratio, its speed [m/s]) of an oscillatory mode, (None, None) if never a pair.

    With ``after_best`` only the speeds from the mode's best damping upwards count: the weave is
    unstable at walking pace, becomes stable at the weave speed and loses damping again at high
    speed, which is the figure that matters.
    """
    if name not in [r.name for r in modes.rules.rules]:
        return None, None
    track = modes.mode(name)
    if not track.present.any():
        return None, None
    zeta = np.where(track.present, track.damping_ratio, np.nan)
    start = int(np.nanargmax(zeta)) if after_best else 0
    i = start + int(np.nanargmin(zeta[start:]))
    return float(zeta[i]), float(track.speeds[i])


def stability_record(modes, critical: dict) -> dict:
    """Critical speeds and the least damping of weave and wobble, None where none in the range.

    Parameters
    ----------
    modes : motodyn_core.stability.Modes
        Labelled modes on a speed grid; the damping figures are taken on that grid.
    critical : dict
        ``{"weave": v_w, "capsize": v_c, "wobble": v_wo}``, each a speed [m/s] or None (from
        :func:`motodyn_core.sharp.critical_speeds` or :func:`motodyn_core.whipple.critical_speeds`).

    Returns
    -------
    dict
        ``*_speed_ms`` and ``*_speed_kmh`` for weave (becomes stable), capsize and wobble (become
        unstable); ``weave_best_damping_ratio`` and its speed; ``weave_least_damping_ratio``, the
        least damping ratio above the speed of the best; ``wobble_least_damping_ratio``; each
        damping figure with its ``..._speed_kmh``.
    """
    def kmh(x):
        return None if x is None else x / KMH

    rec = {}
    for name in ("weave", "capsize", "wobble"):
        v = critical.get(name)
        rec[f"{name}_speed_ms"] = None if v is None else float(v)
    for name in ("weave", "capsize", "wobble"):
        rec[f"{name}_speed_kmh"] = kmh(rec[f"{name}_speed_ms"])
    best = (None, None)
    if "weave" in [r.name for r in modes.rules.rules] and modes.mode("weave").present.any():
        track = modes.mode("weave")
        zeta = np.where(track.present, track.damping_ratio, np.nan)
        i = int(np.nanargmax(zeta))
        best = (float(zeta[i]), float(track.speeds[i]))
    rec["weave_best_damping_ratio"], rec["weave_best_damping_speed_kmh"] = best[0], kmh(best[1])
    z, v = _least_damping(modes, "weave", after_best=True)
    rec["weave_least_damping_ratio"], rec["weave_least_damping_speed_kmh"] = z, kmh(v)
    z, v = _least_damping(modes, "wobble", after_best=False)
    rec["wobble_least_damping_ratio"], rec["wobble_least_damping_speed_kmh"] = z, kmh(v)
    lo, hi = float(modes.speeds[0]), float(modes.speeds[-1])
    rec["range_min_speed_ms"], rec["range_max_speed_ms"] = lo, hi
    return rec


def response_columns(res) -> dict:
    """Time series of a steering-torque response (:func:`motodyn_core.sharp.steer_torque_response`
    or :func:`motodyn_core.whipple.steer_torque_response`).

    ``lateral_m`` is the rear contact's lateral displacement from the line it started on, which
    in the linear model is the path's ``y_m`` (x along that line, y to the right).

    Parameters
    ----------
    res : motodyn_core.sharp.SteerResponse or motodyn_core.whipple.SteerResponse
    """
    deg = 180.0 / math.pi
    return {
        "time_s": res.time,
        "roll_deg": res.roll * deg,
        "steer_deg": res.steer * deg,
        "yaw_rate_rads": res.yaw_rate,
        "lateral_m": res.y,
        "x_m": res.x,
        "y_m": res.y,
        "steer_torque_Nm": res.steer_torque,
        "yaw_deg": res.yaw * deg,
    }


def lap_columns(res) -> dict:
    """A lap's traces, station by station (``python -m motodyn_core lap`` and the lap page's CSV).

    Parameters
    ----------
    res : motodyn_core.laptime.Lap
    """
    return {"distance_m": res.distance, "speed_kmh": res.speed / KMH, "gear": res.gear,
            "engine_rpm": res.engine_speed / RPM, "lean_deg": np.degrees(res.lean),
            "long_accel_ms2": res.long_accel, "lat_accel_ms2": res.lat_accel, "limit": res.limit,
            "time_s": res.time, "curvature_1pm": res.curvature}


def brake_columns(run) -> dict:
    """A braking run's time series (``python -m motodyn_core brake`` and the braking page's CSV).

    Parameters
    ----------
    run : motodyn_core.braking.BrakeRun
    """
    return {"time_s": run.time, "speed_kmh": run.speed / KMH, "deceleration_ms2": run.deceleration,
            "distance_m": run.distance, "front_load_N": run.front_load, "rear_load_N": run.rear_load,
            "limit": run.limit}


def mode_shape_columns(shapes: dict) -> dict:
    """One row per mode and coordinate: magnitude and phase of each mode's eigenvector.

    Parameters
    ----------
    shapes : dict
        {mode name: :class:`motodyn_core.stability.ModeShape`}, each at the same speeds.
        Magnitudes are per unit of the reference coordinate ([m/rad] for lateral motion), phases
        the lead over it; empty cells where the mode is absent.
    """
    cols = {k: [] for k in ("speed_ms", "mode", "coordinate", "unit", "reference", "magnitude",
                            "phase_deg", "real_1s", "imag_rads")}
    for name, sh in shapes.items():
        n = np.shape(sh.magnitude)[0]
        for j, coord in enumerate(sh.coordinates):
            cols["speed_ms"].append(np.asarray(sh.speeds, dtype=float))
            cols["mode"].append(np.full(n, name))
            cols["coordinate"].append(np.full(n, coord))
            cols["unit"].append(np.full(n, sh.units[j]))
            cols["reference"].append(np.asarray(sh.reference).astype(str))
            cols["magnitude"].append(np.asarray(sh.magnitude[:, j], dtype=float))
            cols["phase_deg"].append(np.asarray(sh.phase[:, j], dtype=float) * (180.0 / math.pi))
            cols["real_1s"].append(np.asarray(sh.eigenvalue).real)
            cols["imag_rads"].append(np.asarray(sh.eigenvalue).imag)
    return {k: np.concatenate(v) if v else np.zeros(0) for k, v in cols.items()}


def _cells(values: np.ndarray) -> list[str]:
    """One column's cells: floats with 12 significant digits, masked (NaN) points empty."""
    a = np.ravel(values)
    if a.dtype.kind == "f":
        return ["" if not math.isfinite(x) else format(x, ".12g") for x in a.tolist()]
    if a.dtype.kind == "b":
        return ["true" if x else "false" for x in a.tolist()]
    return [_quote(str(x)) for x in a.tolist()]


def to_csv(columns: dict) -> str:
    """CSV text of equal-length columns; deterministic to the byte for the same input.

    Parameters
    ----------
    columns : dict of array_like
        Equal-length columns, by name. [units as the names say]
    """
    names = list(columns)
    data = [_cells(np.asarray(columns[n])) for n in names]
    n = {len(d) for d in data}
    if len(n) > 1:
        raise ValueError(f"columns differ in length: {sorted(n)}")
    return ",".join(names) + "\n" + "".join(",".join(row) + "\n" for row in zip(*data))


def _quote(s: str) -> str:
    if any(ch in s for ch in ',"\n'):
        return '"' + s.replace('"', '""') + '"'
    return s
