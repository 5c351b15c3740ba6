"""Setups as data: frozen, validated parameter sets that round-trip through JSON.

Every number is SI (m, kg, s, rad, N, W); every field declares its unit and its
allowed range in its metadata, and :class:`_Params.__post_init__` checks them all
in one place. Cross-field checks (centre of gravity inside the wheelbase, tyre
section below the centre of gravity, gear ratios in order) live in the
``_check`` hook of the class that owns both fields.

The thesis's Ducati 848 (Tables 1, 5 and 9) is in :mod:`motodyn_core.presets`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from typing import Any

from .errors import ValidationError
from .tyre import parse_tyre_code
from .units import CV, RPM

__all__ = ["Vehicle", "Published", "Engine", "Transmission", "Tyres", "Chassis", "Setup",
           "RPM", "CV", "SETUP_VERSION", "migrate_setup_dict", "setup_from_json", "setup_to_json"]


def _num(unit: str, lo: float, hi: float, doc: str, *, lo_open: bool = False,
         hi_open: bool = False, integer: bool = False) -> Any:
    """A numeric field with its unit, range and description in metadata."""
    return field(metadata={"unit": unit, "lo": lo, "hi": hi, "lo_open": lo_open,
                           "hi_open": hi_open, "integer": integer, "doc": doc})


def _fmt(x: float) -> str:
    return f"{x:g}"


def _range_text(md: dict) -> str:
    left = "(" if md["lo_open"] else "["
    right = ")" if md["hi_open"] else "]"
    return f"{left}{_fmt(md['lo'])}, {_fmt(md['hi'])}{right} {md['unit']}".rstrip()


def check_number(name: str, value: Any, md: dict) -> float | int:
    """Validate one scalar against its field metadata; return it as float or int.

    Raises
    ------
    ValidationError
        Naming the field, the value, its unit and the allowed range.
    """
    allowed = _range_text(md)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np  # numpy scalars are accepted, nothing else
            ok = isinstance(value, (np.integer, np.floating))
        except ImportError:  # pragma: no cover
            ok = False
        if not ok:
            raise ValidationError(
                f"{name} must be a number, got {type(value).__name__} {value!r}; "
                f"allowed {allowed}", field=name, value=value, unit=md["unit"], allowed=allowed)
    if not math.isfinite(float(value)):
        raise ValidationError(f"{name} = {value!r} is not a finite number; allowed {allowed}",
                              field=name, value=value, unit=md["unit"], allowed=allowed)
    if md["integer"]:
        if float(value) != int(value):
            raise ValidationError(f"{name} = {value!r} must be a whole number; allowed {allowed}",
                                  field=name, value=value, unit=md["unit"], allowed=allowed)
        value = int(value)
    else:
        value = float(value)
    lo, hi = md["lo"], md["hi"]
    below = value <= lo if md["lo_open"] else value < lo
    above = value >= hi if md["hi_open"] else value > hi
    if below or above:
        raise ValidationError(
            f"{name} = {_fmt(value)} {md['unit']} is out of range: allowed {allowed}".replace("  ", " "),
            field=name, value=value, unit=md["unit"], allowed=allowed)
    return value


class _Params:
    """Base of every parameter dataclass: validation in one place."""

    _section = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if "unit" in f.metadata:
                v = check_number(f"{self._section}.{f.name}", getattr(self, f.name), f.metadata)
                object.__setattr__(self, f.name, v)
        self._check()

    def _check(self) -> None:
        """Cross-field checks; subclasses override."""

    def _fail(self, name: str, value: Any, unit: str, allowed: str, why: str) -> None:
        raise ValidationError(f"{self._section}.{name} = {value!r} {unit}: {why}; allowed {allowed}",
                              field=f"{self._section}.{name}", value=value, unit=unit,
                              allowed=allowed)

    def to_dict(self) -> dict:
        """Plain JSON-ready dict of this section (tuples become lists)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            out[f.name] = [list(x) if isinstance(x, tuple) else x for x in v] \
                if isinstance(v, tuple) else v
        return out

    @classmethod
    def from_dict(cls, data: Any):
        """Build the section from a dict with exactly its keys (see :func:`_exact_keys`)."""
        names = [f.name for f in dataclasses.fields(cls)]
        _exact_keys(cls._section, data, names)
        return cls(**{n: data[n] for n in names})


def _exact_keys(section: str, data: Any, names: list[str]) -> None:
    """Reject anything but a dict with exactly ``names`` as keys, naming the culprits."""
    where = section or "setup"
    if not isinstance(data, dict):
        raise ValidationError(f"{where} must be a JSON object, got {type(data).__name__}",
                              field=where, value=data)
    unknown = sorted(str(k) for k in data if k not in names)
    missing = [n for n in names if n not in data]
    if unknown or missing:
        parts = []
        if unknown:
            parts.append("unknown key(s) " + ", ".join(f"{where}.{k}" for k in unknown))
        if missing:
            parts.append("missing key(s) " + ", ".join(f"{where}.{k}" for k in missing))
        raise ValidationError(f"{where}: " + "; ".join(parts), field=where)


@dataclass(frozen=True, kw_only=True)
class Vehicle(_Params):
    """What both variants share: wheelbase, air, rolling resistance, gravity (thesis 1.2, Table 5).

    The machine's mass, centre of gravity and wheel radii are not here: the corrected models
    derive them from :class:`Chassis` and the tyres (:func:`motodyn_core.machine.mass_properties`),
    the as-published ones read the thesis's chapter values in :class:`Published`.
    """

    _section = "vehicle"
    wheelbase: float = _num("m", 0.8, 2.5, "Wheelbase p")
    drag_area: float = _num("m^2", 0.05, 2.0, "Drag area C_D*A")
    air_density: float = _num("kg/m^3", 0.5, 1.5, "Air density rho")
    rolling_coefficient: float = _num("", 0.0, 0.1, "Rolling-resistance coefficient f_w")
    gravity: float = _num("m/s^2", 9.0, 10.5, "Gravitational acceleration g")


@dataclass(frozen=True, kw_only=True)
class Published(_Params):
    """The thesis's own chapter values, used by the as-published models only (docs/MODEL.md 7.1).

    The thesis describes its motorcycle twice, inconsistently: chapter 1 (Table 5) a 260 kg
    machine with its centre of gravity 0.461 m high and a 0.316 m rolling radius; chapter 2
    (Table 9) a 217.5 kg rear frame and a 30.7 kg front frame, the rear frame's centre 0.616 m
    high, wheels of 0.305 m. The as-published variants keep these numbers so that the thesis's
    figures reproduce; the corrected variants never read them.
    """

    _section = "published"
    mass: float = _num("kg", 50.0, 1000.0, "Mass of motorcycle and rider, as published (Table 5)")
    cg_height: float = _num("m", 0.1, 1.5, "Height h of the centre of gravity, as published (Table 5)")
    cg_from_rear: float = _num("m", 0.0, 2.5, "Distance b of the centre of gravity ahead of the "
                               "rear contact point, as published (Table 5)", lo_open=True, hi_open=True)
    rear_rolling_radius: float = _num("m", 0.15, 0.6, "Rolling radius of the rear tyre, as published "
                                      "(Table 5)")
    front_wheel_radius: float = _num("m", 0.15, 0.6, "Front wheel radius R_f of the published handlebar "
                                     "torque (Table 9)")


@dataclass(frozen=True, kw_only=True)
class Engine(_Params):
    """Full-throttle power curve as breakpoints, linear in between (thesis 1.3, Table 1).

    ``speeds`` are engine speeds [rad/s], strictly increasing; ``powers`` the power at each [W].
    The curve must reach the rev limit (``rev_limit`` at most the last breakpoint), so the
    corrected models, which stop the engine at the rev limit, never use power the curve does not
    give. Outside the breakpoints (docs/model/rectilinear.md 2.2,
    :func:`motodyn_core.driveline.engine_power`): below the first, the first breakpoint's torque is held; above the last, the last piece
    continues down to zero power and no further (the thesis's results need Table 1's last piece
    continued to about 14300 rpm); a model that would run the engine above the last breakpoint
    of a curve whose last piece does not fall raises :class:`ValidationError`.
    """

    _section = "engine"
    speeds: tuple[float, ...] = field(metadata={"doc": "Engine speed breakpoints [rad/s]"})
    powers: tuple[float, ...] = field(metadata={"doc": "Power at each breakpoint [W]"})
    rev_limit: float = _num("rad/s", 100.0, 3000.0, "Rev limiter engine speed")

    def __post_init__(self) -> None:
        speeds = self._series("speeds", self.speeds, "rad/s", 0.0, 3000.0)
        powers = self._series("powers", self.powers, "W", 0.0, 2.0e6)
        if len(speeds) != len(powers):
            self._fail("powers", list(self.powers), "W", f"{len(speeds)} values",
                       f"needs one power per engine speed ({len(speeds)} speeds, "
                       f"{len(powers)} powers)")
        if len(speeds) < 2:
            self._fail("speeds", list(self.speeds), "rad/s", "at least 2 breakpoints",
                       "a power curve needs at least two breakpoints")
        for i in range(1, len(speeds)):
            if speeds[i] <= speeds[i - 1]:
                self._fail("speeds", list(self.speeds), "rad/s", "strictly increasing values",
                           f"breakpoint {i} ({speeds[i]:g}) is not above breakpoint {i - 1} "
                           f"({speeds[i - 1]:g})")
        if max(powers) <= 0.0:
            self._fail("powers", list(self.powers), "W", "at least one positive value",
                       "the engine must deliver some power")
        object.__setattr__(self, "speeds", speeds)
        object.__setattr__(self, "powers", powers)
        super().__post_init__()

    def _series(self, name: str, values: Any, unit: str, lo: float, hi: float) -> tuple:
        if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
            self._fail(name, values, unit, "a list of numbers", "must be a list")
        md = {"unit": unit, "lo": lo, "hi": hi, "lo_open": False, "hi_open": False,
              "integer": False}
        return tuple(check_number(f"{self._section}.{name}[{i}]", v, md)
                     for i, v in enumerate(values))

    def _check(self) -> None:
        lo, hi = self.speeds[0], self.speeds[-1]
        allowed = f"above {lo:g} rad/s ({lo / RPM:.0f} rpm), at most {hi:g} rad/s ({hi / RPM:.0f} rpm)"
        if self.rev_limit <= lo:
            self._fail("rev_limit", self.rev_limit, "rad/s", allowed,
                       "the rev limit must lie above the first breakpoint")
        if self.rev_limit > hi * (1.0 + 1e-12):
            self._fail("rev_limit", self.rev_limit, "rad/s", allowed,
                       f"the power curve ends at {hi / RPM:.0f} rpm, below the rev limit "
                       f"{self.rev_limit / RPM:.0f} rpm; give the power at the rev limit "
                       "(a breakpoint at or above it) or lower the limit")


@dataclass(frozen=True, kw_only=True)
class Transmission(_Params):
    """Gearbox, primary and final drive (thesis Figure 12, Table 2).

    ``gears`` are (driven, driving) tooth pairs, first gear first; the ratios
    must fall from gear to gear.
    """

    _section = "transmission"
    gears: tuple[tuple[int, int], ...] = field(metadata={"doc": "Gear tooth pairs (driven, driving)"})
    primary_ratio: float = _num("", 0.5, 5.0, "Primary drive ratio")
    front_sprocket: int = _num("teeth", 8, 30, "Front (gearbox) sprocket", integer=True)
    rear_sprocket: int = _num("teeth", 20, 80, "Rear (wheel) sprocket", integer=True)
    efficiency: float = _num("", 0.5, 1.0, "Driveline efficiency (used by the corrected model only)")

    def __post_init__(self) -> None:
        gears = self.gears
        if isinstance(gears, (str, bytes, dict)) or not hasattr(gears, "__iter__"):
            self._fail("gears", gears, "teeth", "a list of [driven, driving] pairs", "must be a list")
        md = {"unit": "teeth", "lo": 5, "hi": 100, "lo_open": False, "hi_open": False,
              "integer": True}
        pairs = []
        for i, pair in enumerate(gears):
            if isinstance(pair, (str, bytes, dict)) or not hasattr(pair, "__len__") or len(pair) != 2:
                self._fail(f"gears[{i}]", pair, "teeth", "[driven, driving]",
                           "each gear is a pair of tooth counts")
            pairs.append((check_number(f"transmission.gears[{i}][0]", pair[0], md),
                          check_number(f"transmission.gears[{i}][1]", pair[1], md)))
        if not 1 <= len(pairs) <= 8:
            self._fail("gears", gears, "teeth", "1 to 8 gears", f"has {len(pairs)} gears")
        object.__setattr__(self, "gears", tuple(pairs))
        super().__post_init__()

    def _check(self) -> None:
        r = self.gear_ratios
        for i in range(1, len(r)):
            if r[i] >= r[i - 1]:
                self._fail("gears", [list(g) for g in self.gears], "teeth",
                           "ratios falling from first gear to top gear",
                           f"gear {i + 1} ratio {r[i]:.4f} is not below gear {i} ratio {r[i - 1]:.4f}")

    @property
    def gear_ratios(self) -> tuple[float, ...]:
        """Gearbox ratio of each gear, driven/driving. [-]"""
        return tuple(a / b for a, b in self.gears)

    @property
    def final_ratio(self) -> float:
        """Final drive ratio, rear/front sprocket. [-]"""
        return self.rear_sprocket / self.front_sprocket

    def overall_ratio(self, gear: int) -> float:
        """Engine revolutions per rear-wheel revolution in ``gear``. [-]

        Parameters
        ----------
        gear : int
            The gear, 1-based. [-]
        """
        if not 1 <= gear <= len(self.gears):
            raise ValidationError(f"gear = {gear!r} does not exist: allowed 1 to {len(self.gears)}",
                                  field="gear", value=gear, allowed=f"1 to {len(self.gears)}")
        return self.gear_ratios[gear - 1] * self.primary_ratio * self.final_ratio


@dataclass(frozen=True, kw_only=True)
class Tyres(_Params):
    """Tyre size codes (thesis 1.1), e.g. ``"180/55 ZR17"``."""

    _section = "tyres"
    front: str = field(metadata={"doc": "Front tyre size code"})
    rear: str = field(metadata={"doc": "Rear tyre size code"})

    def _check(self) -> None:
        for name in ("front", "rear"):
            code = getattr(self, name)
            if not isinstance(code, str):
                self._fail(name, code, "", "a size code such as 180/55-17", "must be text")
            try:
                parse_tyre_code(code)
            except ValidationError as exc:
                raise ValidationError(f"tyres.{name}: {exc}", field=f"tyres.{name}",
                                      value=code, allowed=exc.allowed) from None


@dataclass(frozen=True, kw_only=True)
class Chassis(_Params):
    """The machine as bodies: rear frame with rider, front frame, wheels (thesis Table 9).

    Table 9 is Sharp's (1971) standard machine (docs/MODEL.md 7.1). Every corrected model
    derives the total mass and centre of gravity from these bodies, and the wheel radii from
    the tyre codes (:func:`motodyn_core.machine.mass_properties`). Stiffnesses are force per
    radian (docs/MODEL.md 5, erratum 1). The wheelbase, air density and drag area come from
    :class:`Vehicle`.
    """

    _section = "chassis"
    trail: float = _num("m", 0.0, 0.3, "Trail a")
    caster: float = _num("rad", 0.0, math.radians(45.0), "Caster angle epsilon")
    steering_lock: float = _num("rad", math.radians(5.0), math.radians(60.0), "Steering lock")
    front_mass: float = _num("kg", 1.0, 100.0, "Front assembly mass M_f")
    front_cg_offset: float = _num("m", -0.2, 0.2, "Front assembly centre ahead of the steering axis e")
    front_cg_height: float = _num("m", 0.0, 1.5, "Height h_f of the steering-axis point the front "
                                  "assembly's centre is offset from")
    front_roll_inertia: float = _num("kg*m^2", 0.0, 20.0, "Front assembly I_xf, about an axis "
                                     "perpendicular to the steering axis")
    front_yaw_inertia: float = _num("kg*m^2", 0.0, 20.0, "Front assembly I_zf, about the steering axis")
    steering_damping: float = _num("N*m*s/rad", 0.0, 100.0, "Steering damper c (stability model; no "
                                   "effect in steady state)")
    front_wheel_inertia: float = _num("kg*m^2", 0.0, 5.0, "Front wheel spin inertia I_wf")
    front_cornering_stiffness: float = _num("N/rad", 100.0, 1.0e6, "Front cornering stiffness K_lambda_f")
    front_camber_stiffness: float = _num("N/rad", 0.0, 1.0e6, "Front camber stiffness K_phi_f")
    front_relaxation_length: float = _num("m", 0.0, 2.0, "Front tyre relaxation length sigma_f "
                                          "(Sharp 1971: 0.8 ft)", lo_open=True)
    rear_mass: float = _num("kg", 30.0, 1000.0, "Rear assembly mass M_r (with rider)")
    rear_cg_from_rear: float = _num("m", 0.0, 2.5, "Rear assembly centre ahead of the rear contact b_r",
                                    lo_open=True, hi_open=True)
    rear_cg_height: float = _num("m", 0.1, 1.5, "Rear assembly centre height h_r")
    rear_roll_inertia: float = _num("kg*m^2", 0.0, 200.0, "Rear assembly I_xr")
    rear_yaw_inertia: float = _num("kg*m^2", 0.0, 200.0, "Rear assembly I_zr")
    rear_product_inertia: float = _num("kg*m^2", -50.0, 50.0, "Rear assembly product I_xz")
    rear_wheel_inertia: float = _num("kg*m^2", 0.0, 5.0, "Rear wheel spin inertia I_wr (with the "
                                     "engine's geared flywheel)")
    rear_cornering_stiffness: float = _num("N/rad", 100.0, 1.0e6, "Rear cornering stiffness K_lambda_r")
    rear_camber_stiffness: float = _num("N/rad", 0.0, 1.0e6, "Rear camber stiffness K_phi_r")
    rear_relaxation_length: float = _num("m", 0.0, 2.0, "Rear tyre relaxation length sigma_r "
                                         "(Sharp 1971: 0.8 ft)", lo_open=True)

    def fork_offset(self, front_wheel_radius: float) -> float:
        """Fork offset implied by trail and caster, d = R_f sin(eps) - a cos(eps) (MODEL.md 5.5). [m]

        Parameters
        ----------
        front_wheel_radius : float
            R_f. [m]
        """
        return front_wheel_radius * math.sin(self.caster) - self.trail * math.cos(self.caster)


_SECTIONS = {"vehicle": Vehicle, "published": Published, "engine": Engine,
             "transmission": Transmission, "tyres": Tyres, "chassis": Chassis}

#: Version of the setup document that :meth:`Setup.to_dict` writes.
SETUP_VERSION = 2
#: Defaults of fields added since version 1, for documents that lack them (Sharp 1971, 0.8 ft).
_V2_DEFAULTS = {"front_relaxation_length": 0.244, "rear_relaxation_length": 0.244}


@dataclass(frozen=True, kw_only=True)
class Setup:
    """A whole motorcycle: a name and six sections.

    Use :func:`motodyn_core.presets.ducati_848` for the thesis's machine and
    :func:`dataclasses.replace` for variants.
    """

    name: str
    vehicle: Vehicle
    published: Published
    engine: Engine
    transmission: Transmission
    tyres: Tyres
    chassis: Chassis

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not 0 < len(self.name) <= 80:
            raise ValidationError(f"name = {self.name!r}: must be text of 1 to 80 characters",
                                  field="name", value=self.name, allowed="1 to 80 characters")
        for key, cls in _SECTIONS.items():
            if not isinstance(getattr(self, key), cls):
                raise ValidationError(f"{key} must be a {cls.__name__}", field=key)
        p = self.vehicle.wheelbase
        for name, b in (("chassis.rear_cg_from_rear", self.chassis.rear_cg_from_rear),
                        ("published.cg_from_rear", self.published.cg_from_rear)):
            if b >= p:
                raise ValidationError(
                    f"{name} = {b:g} m: the centre of gravity must lie between the wheel contacts; "
                    f"allowed (0, {p:g}) m", field=name, value=b, unit="m", allowed=f"(0, {p:g}) m")
        t = self.section_radius
        for name, h in (("published.cg_height", self.published.cg_height),
                        ("chassis.rear_cg_height", self.chassis.rear_cg_height)):
            if h <= t:
                raise ValidationError(
                    f"{name} = {h:g} m is not above the rear tyre's cross-section radius "
                    f"{t:g} m ({self.tyres.rear}); allowed above {t:g} m",
                    field=name, value=h, unit="m", allowed=f"above {t:g} m")
        from .machine import mass_properties   # the machine module builds on this one
        mp = mass_properties(self)
        if not 0.0 < mp.cg_from_rear < p:
            raise ValidationError(
                f"the machine's centre of gravity lies {mp.cg_from_rear:.3f} m ahead of the rear "
                f"contact, outside the wheelbase; move chassis.rear_cg_from_rear or the front "
                f"assembly; allowed (0, {p:g}) m", field="chassis.rear_cg_from_rear",
                value=self.chassis.rear_cg_from_rear, unit="m", allowed=f"(0, {p:g}) m")
        if mp.cg_height <= t:
            raise ValidationError(
                f"the machine's centre of gravity is {mp.cg_height:.3f} m high, not above the rear "
                f"tyre's cross-section radius {t:g} m; allowed above {t:g} m",
                field="chassis.rear_cg_height", value=self.chassis.rear_cg_height, unit="m",
                allowed=f"above {t:g} m")

    @property
    def section_radius(self) -> float:
        """Cross-section radius t of the rear tyre, half its width (MODEL.md 1). [m]"""
        return parse_tyre_code(self.tyres.rear).section_radius

    def to_dict(self) -> dict:
        """JSON-ready nested dict of the current version; :meth:`from_dict` inverts it exactly."""
        out: dict[str, Any] = {"version": SETUP_VERSION, "name": self.name}
        out.update({k: getattr(self, k).to_dict() for k in _SECTIONS})
        return out

    @classmethod
    def from_dict(cls, data: Any) -> "Setup":
        """Build and validate a setup, migrating older documents (:func:`migrate_setup_dict`).

        Unknown or missing keys raise :class:`ValidationError`.
        """
        data = migrate_setup_dict(data)
        _exact_keys("", data, ["version", "name", *_SECTIONS])
        sections = {k: c.from_dict(data[k]) for k, c in _SECTIONS.items()}
        return cls(name=data["name"], **sections)


def migrate_setup_dict(data: Any) -> Any:
    """Bring a setup document to :data:`SETUP_VERSION`; documents of the current version pass as they are.

    Version 1 (no ``"version"`` key; motodyn before the consistent machine) had the sections
    ``vehicle`` (with mass, cg_height, cg_from_rear and rear_rolling_radius) and ``cornering``
    (with front_wheel_radius and rear_wheel_radius). The migration (docs/MODEL.md 7.2):

    - ``vehicle.mass``, ``cg_height``, ``cg_from_rear``, ``rear_rolling_radius`` and
      ``cornering.front_wheel_radius`` move to ``published``: they were the thesis's chapter
      values, and only the as-published models read them now;
    - ``cornering`` becomes ``chassis``, without the wheel radii (the corrected models take the
      tyre codes' radii) and with the tyre relaxation lengths added at 0.244 m;
    - ``cornering.rear_wheel_radius`` is dropped: no model reads it any more.

    Anything that is not a version-1 document of that shape is returned unchanged, for
    :meth:`Setup.from_dict` to reject with its reason.

    Parameters
    ----------
    data : object
        A parsed setup document (normally a dict).
    """
    if not isinstance(data, dict) or "version" in data:
        if isinstance(data, dict) and data.get("version") not in (None, SETUP_VERSION):
            raise ValidationError(f"setup version {data.get('version')!r} is not known; allowed 1 "
                                  f"(no version key) or {SETUP_VERSION}", field="version",
                                  value=data.get("version"), allowed=f"1 or {SETUP_VERSION}")
        return data
    vehicle, cornering = data.get("vehicle"), data.get("cornering")
    if not isinstance(vehicle, dict) or not isinstance(cornering, dict):
        return data
    moved = ("mass", "cg_height", "cg_from_rear", "rear_rolling_radius")
    out = {k: v for k, v in data.items() if k not in ("vehicle", "cornering")}
    out["version"] = SETUP_VERSION
    out["vehicle"] = {k: v for k, v in vehicle.items() if k not in moved}
    out["published"] = {k: vehicle[k] for k in moved if k in vehicle}
    if "front_wheel_radius" in cornering:
        out["published"]["front_wheel_radius"] = cornering["front_wheel_radius"]
    chassis = {k: v for k, v in cornering.items() if k not in ("front_wheel_radius", "rear_wheel_radius")}
    for k, v in _V2_DEFAULTS.items():
        chassis.setdefault(k, v)
    out["chassis"] = chassis
    return out


#: Largest setup document accepted (a real one is about 2 kB).
MAX_JSON_BYTES = 64 * 1024


def _reject_constant(token: str) -> Any:
    raise ValidationError(f"setup file contains {token}, which is not a number a setup can hold",
                          field="setup", value=token)


def setup_from_json(text: str | bytes) -> Setup:
    """Parse and validate a setup document.

    Rejects, with a :class:`ValidationError` that says why: documents over
    :data:`MAX_JSON_BYTES`, bytes that are not UTF-8, malformed JSON, ``NaN`` or
    ``Infinity`` literals, deep nesting, wrong types, unknown or missing keys,
    and every value out of range. Nothing in the document is evaluated. Documents of an
    earlier version are migrated (:func:`migrate_setup_dict`).

    Parameters
    ----------
    text : str or bytes
        The JSON document (bytes must be UTF-8).
    """
    if isinstance(text, (bytes, bytearray)):
        if len(text) > MAX_JSON_BYTES:
            raise ValidationError(f"setup file is {len(text)} bytes; allowed at most {MAX_JSON_BYTES}",
                                  field="setup")
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ValidationError(f"setup file is not UTF-8 text ({exc.reason} at byte {exc.start})",
                                  field="setup") from None
    if not isinstance(text, str):
        raise ValidationError("setup document must be text", field="setup")
    if len(text.encode("utf-8", "surrogatepass")) > MAX_JSON_BYTES:
        raise ValidationError(f"setup file is larger than {MAX_JSON_BYTES} bytes", field="setup")
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise ValidationError("setup file is nested too deeply", field="setup") from None
    except json.JSONDecodeError as exc:
        raise ValidationError(f"setup file is not valid JSON: {exc.msg} at line {exc.lineno} "
                              f"column {exc.colno}", field="setup") from None
    try:
        return Setup.from_dict(data)
    except RecursionError:  # pragma: no cover - from_dict recurses only to fixed depth
        raise ValidationError("setup file is nested too deeply", field="setup") from None
    except TypeError as exc:
        raise ValidationError(f"setup file has a value of the wrong type: {exc}", field="setup") from None


def setup_to_json(setup: Setup, *, indent: int | None = 2) -> str:
    """Serialise a setup; floats are written with full precision, so the trip is exact.

    Parameters
    ----------
    setup : Setup
    indent : int or None
        JSON indentation, None for one line. [characters]
    """
    return json.dumps(setup.to_dict(), indent=indent, allow_nan=False)
