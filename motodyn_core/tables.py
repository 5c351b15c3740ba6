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
