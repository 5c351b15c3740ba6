"""Setups A and B: every value a model uses, copy and reset, JSON download and upload, a shareable link."""

import dataclasses
import math
import re

import streamlit as st

from motodyn_core import Setup, ValidationError, ducati_848, mass_properties, setup_from_json, setup_to_json
from motodyn_core.setup import CV, RPM
from motodyn_ui import page, state
from motodyn_ui.figures_setup import ABOVE_LAST_POINT, power_curve_figure

page.header("Setups A and B", "Edit every value of either setup, then apply. A change is validated as a whole: "
                              "a rejected one leaves the setup as it was, and the form shows the setup's values "
                              "again. The page's address always carries both setups.")

STABILITY = " Used by the stability model (coming); no page uses it yet."


@dataclasses.dataclass(frozen=True)
class Field:
    """One number of the form: its setup path, what a rider calls it, its unit on screen."""

    path: str
    label: str
    unit: str = ""
    to_ui: float = 1.0          # shown value = SI value * to_ui (deg, rpm)
    note: str = ""

    def shown(self, si: float) -> float:
        return si * self.to_ui

    def si(self, shown: float) -> float:
        return shown / self.to_ui

    def text(self) -> str:
        text = f"{self.label} [{self.unit}]" if self.unit else self.label
        return f"{text} (stability model)" if self.note == STABILITY else text


DEG = 180.0 / math.pi
# Sections in the order a rider describes the machine; every field here is read by a model
# (motodyn_core.rectilinear, turning, gearing, machine) or, where noted, by the coming stability model.
SECTIONS = {
    "Machine: rear frame with rider": [
        Field("chassis.rear_mass", "Mass M_r (frame, engine, rider)", "kg"),
        Field("chassis.rear_cg_from_rear", "Centre of gravity b_r ahead of the rear contact", "m"),
        Field("chassis.rear_cg_height", "Centre of gravity height h_r", "m"),
        Field("chassis.rear_roll_inertia", "Roll inertia I_xr", "kg·m²"),
        Field("chassis.rear_yaw_inertia", "Yaw inertia I_zr", "kg·m²", note=STABILITY),
        Field("chassis.rear_product_inertia", "Product of inertia I_xz", "kg·m²"),
        Field("chassis.rear_wheel_inertia", "Rear wheel spin inertia I_wr (with the geared flywheel)", "kg·m²"),
        Field("vehicle.wheelbase", "Wheelbase p", "m"),
    ],
    "Front assembly": [
        Field("chassis.front_mass", "Mass M_f (fork, wheel, bars)", "kg"),
        Field("chassis.front_cg_offset", "Centre e ahead of the steering axis", "m"),
        Field("chassis.front_cg_height", "Height h_f of the axis point it is offset from", "m"),
        Field("chassis.front_roll_inertia", "Inertia I_xf (perpendicular to the steering axis)", "kg·m²",
              note=STABILITY),
        Field("chassis.front_yaw_inertia", "Inertia I_zf (about the steering axis)", "kg·m²", note=STABILITY),
        Field("chassis.front_wheel_inertia", "Front wheel spin inertia I_wf", "kg·m²"),
        Field("chassis.trail", "Trail a", "m"),
        Field("chassis.caster", "Caster angle ε", "deg", DEG),
        Field("chassis.steering_lock", "Steering lock", "deg", DEG),
        Field("chassis.steering_damping", "Steering damper c", "N·m·s/rad", note=STABILITY),
    ],
    "Tyres": [
        Field("chassis.front_cornering_stiffness", "Front cornering stiffness K_λf", "N/rad"),
        Field("chassis.front_camber_stiffness", "Front camber stiffness K_φf", "N/rad"),
        Field("chassis.rear_cornering_stiffness", "Rear cornering stiffness K_λr", "N/rad"),
        Field("chassis.rear_camber_stiffness", "Rear camber stiffness K_φr", "N/rad"),
        Field("chassis.front_relaxation_length", "Front relaxation length σ_f", "m", note=STABILITY),
        Field("chassis.rear_relaxation_length", "Rear relaxation length σ_r", "m", note=STABILITY),
    ],
    "Engine": [
        Field("engine.rev_limit", "Rev limit", "rpm", 1.0 / RPM),
    ],
    "Transmission": [
        Field("transmission.primary_ratio", "Primary drive ratio"),
        Field("transmission.front_sprocket", "Front (gearbox) sprocket", "teeth"),
        Field("transmission.rear_sprocket", "Rear (wheel) sprocket", "teeth"),
        Field("transmission.efficiency", "Driveline efficiency (corrected model)"),
    ],
    "Air and road": [
        Field("vehicle.drag_area", "Drag area C_D·A", "m²"),
        Field("vehicle.air_density", "Air density ρ", "kg/m³"),
        Field("vehicle.rolling_coefficient", "Rolling-resistance coefficient f_w"),
        Field("vehicle.gravity", "Gravitational acceleration g", "m/s²"),
    ],
    "As published (thesis chapter values, used only by the as-published models)": [
        Field("published.mass", "Mass with rider (Table 5)", "kg"),
        Field("published.cg_height", "Centre of gravity height h (Table 5)", "m"),
        Field("published.cg_from_rear", "Centre of gravity b ahead of the rear contact (Table 5)", "m"),
        Field("published.rear_rolling_radius", "Rear rolling radius (Table 5)", "m"),
        Field("published.front_wheel_radius", "Front wheel radius R_f, handlebar torque (Table 9)", "m"),
    ],
}
FIELDS = {f.path: f for fields in SECTIONS.values() for f in fields}
# The form's text fields that are not single numbers, with the section they are drawn in.
TEXTS = {"name": "Name", "tyres.front": "Front tyre size code", "tyres.rear": "Rear tyre size code",
         "transmission.gears": "Gears: driven/driving teeth, first gear first",
         "engine.curve": "Power curve: rpm:CV pairs, rising rpm"}
LABELS = {**{p: f.label for p, f in FIELDS.items()}, **TEXTS, "engine.speeds": TEXTS["engine.curve"],
          "engine.powers": TEXTS["engine.curve"]}


def metadata(path: str) -> dict:
    sec, name = path.split(".")
    cls = type(getattr(ducati_848(), sec))
    return next(f.metadata for f in dataclasses.fields(cls) if f.name == name)


def number_text(x: float) -> str:
    return f"{x:.6g}"


def setup_texts(s: Setup) -> dict:
    """What each field of the form shows for setup ``s``."""
    out = {p: number_text(f.shown(state.field_value(s, p))) for p, f in FIELDS.items()}
    out.update({"name": s.name, "tyres.front": s.tyres.front, "tyres.rear": s.tyres.rear,
                "transmission.gears": ", ".join(f"{a}/{b}" for a, b in s.transmission.gears),
                "engine.curve": ", ".join(f"{w / RPM:.0f}:{p / CV:.4g}"
                                          for w, p in zip(s.engine.speeds, s.engine.powers))})
    return out


def friendly(message: str) -> str:
    """A core message with the setup's internal names (``chassis.rear_cg_height``) replaced by labels."""
    def label(m):
        base = m.group(1)
        return LABELS.get(base, base.split(".")[-1].replace("_", " "))
    return re.sub(r"\b((?:vehicle|published|engine|transmission|tyres|chassis)\.[a-z_]+)(?:\[\d+\])*", label, message)


def error_path(exc: ValidationError) -> str:
    """The form field a core error belongs to."""
    f = (exc.field or "").split("[")[0]
    if f in ("engine.speeds", "engine.powers"):
        return "engine.curve"
    if f.startswith("transmission.gears"):
        return "transmission.gears"
    return f if f in FIELDS or f in TEXTS else "name"


def allowed_text(md: dict, fld: Field) -> str:
    lo, hi = fld.shown(md["lo"]), fld.shown(md["hi"])
    unit = f" {fld.unit}" if fld.unit else ""
    low = f"above {lo:g}" if md["lo_open"] else f"from {lo:g}"
    high = f"below {hi:g}" if md["hi_open"] else f"to {hi:g}"
    return f"{low}{unit} {high}{unit}" if md["lo_open"] or md["hi_open"] else f"{low} {high}{unit}"


def parse_number(fld: Field, text: str) -> float:
    """The SI value of a field's text; ValidationError in the field's own unit and words."""
    md, unit = metadata(fld.path), f" {fld.unit}" if fld.unit else ""
    text = text.strip().replace(",", ".")
    if not text:
        raise ValidationError(f"{fld.label} is empty: type a value ({allowed_text(md, fld)})", field=fld.path)
    try:
        x = float(text)
    except ValueError:
        raise ValidationError(f"{fld.label}: {text!r} is not a number", field=fld.path) from None
    if md["integer"] and x != int(x):
        raise ValidationError(f"{fld.label}: {text}{unit} must be a whole number", field=fld.path)
    lo, hi = fld.shown(md["lo"]), fld.shown(md["hi"])
    eps = 1e-9 * max(abs(lo), abs(hi), 1.0)     # 45 deg is 45.000000000000007 after two conversions
    if (x <= lo if md["lo_open"] else x < lo - eps) or (x >= hi if md["hi_open"] else x > hi + eps):
        raise ValidationError(f"{fld.label}: {x:g}{unit} is out of range; allowed {allowed_text(md, fld)}",
                              field=fld.path)
    if md["integer"]:
        return int(x)
    si = fld.si(x)
    return min(max(si, md["lo"]), md["hi"])    # the unit conversion must not round past a limit


def pairs(text: str, sep: str, what: str, path: str) -> list[list[float]]:
    out = []
    for item in (x.strip() for x in text.split(",")):
        if not item:
            continue
        parts = item.split(sep)
        try:
            if len(parts) != 2:
                raise ValueError
            out.append([float(parts[0]), float(parts[1])])
        except ValueError:
            raise ValidationError(f"{what}: {item!r} is not written as a{sep}b", field=path) from None
    return out


def parse_curve(text: str, rev_limit_rpm: float | None) -> tuple[list[float], list[float]]:
    """Breakpoints [rad/s] and powers [W] of the curve text, checked in the rpm and CV the user typed."""
    what = "Power curve"
    curve = pairs(text, ":", what, "engine.curve")
    if len(curve) < 2:
        raise ValidationError(f"{what}: needs at least two rpm:CV points", field="engine.curve")
    top_rpm, top_cv = 3000.0 / RPM, 2.0e6 / CV
    for i, (r, p) in enumerate(curve):
        if not 0 <= r <= top_rpm:
            raise ValidationError(f"{what}: {r:g} rpm is out of range; allowed 0 to {top_rpm:.0f} rpm",
                                  field="engine.curve")
        if not 0 <= p <= top_cv:
            raise ValidationError(f"{what}: {p:g} CV at {r:g} rpm is out of range; allowed 0 to {top_cv:.0f} CV",
                                  field="engine.curve")
        if i and r <= curve[i - 1][0]:
            raise ValidationError(f"{what}: {r:g} rpm does not come after {curve[i - 1][0]:g} rpm; the rpm "
                                  f"must rise from point to point", field="engine.curve")
    if max(p for _, p in curve) <= 0:
        raise ValidationError(f"{what}: the engine must deliver some power", field="engine.curve")
    if rev_limit_rpm is not None and rev_limit_rpm <= curve[0][0]:
        raise ValidationError(f"Rev limit: {rev_limit_rpm:g} rpm must lie above the curve's first point "
                              f"({curve[0][0]:g} rpm)", field="engine.rev_limit")
    return [r * RPM for r, _ in curve], [p * CV for _, p in curve]


def from_form(key: str, s: Setup) -> tuple[Setup | None, dict]:
    """The setup the form describes, or None and the errors by field (each in the field's words)."""
    text = {p: st.session_state[f"{key}.{p}"] for p in [*FIELDS, *TEXTS]}
    d, errors = s.to_dict(), {}
    d["name"] = text["name"].strip()
    for p, fld in FIELDS.items():
        try:
            sec, name = p.split(".")
            d[sec][name] = parse_number(fld, text[p])
        except ValidationError as exc:
            errors[p] = str(exc)
    d["tyres"] = {"front": text["tyres.front"].strip(), "rear": text["tyres.rear"].strip()}
    try:
        d["transmission"]["gears"] = [[int(a), int(b)] if a == int(a) and b == int(b) else [a, b]
                                      for a, b in pairs(text["transmission.gears"], "/", "Gears",
                                                        "transmission.gears")]
    except ValidationError as exc:
        errors["transmission.gears"] = str(exc)
    try:
        rev = d["engine"]["rev_limit"] / RPM if "engine.rev_limit" not in errors else None
        d["engine"]["speeds"], d["engine"]["powers"] = parse_curve(text["engine.curve"], rev)
    except ValidationError as exc:
        errors[error_path(exc)] = str(exc)
    if errors:
        return None, errors
    try:
        return Setup.from_dict(d), {}
    except ValidationError as exc:
        return None, {error_path(exc): friendly(str(exc))}


def submit(which: str) -> None:
    """The form's Apply: runs before the page is drawn, so that errors appear under their fields."""
    key = f"set_{which}"
    new, errors = from_form(key, state.get(which))
    if errors:
        st.session_state[f"_errors_{which}"] = errors
        for p in [*FIELDS, *TEXTS]:                  # the fields show the setup again, not what was rejected
            st.session_state["_sync"].pop(f"{key}.{p}", None)
        return
    st.session_state.pop(f"_errors_{which}", None)
    state.put(which, new)
    st.session_state[f"_applied_{which}"] = f"Setup {which} updated."


def field(where, key: str, which: str, path: str, label: str, help: str | None = None) -> None:
    where.text_input(label, key=f"{key}.{path}", help=help)
    if msg := st.session_state.get(f"_errors_{which}", {}).get(path):
        where.error(f"Not applied: {msg}")


def form(which: str) -> None:
    s = state.get(which)
    key = f"set_{which}"
    for p, t in setup_texts(s).items():
        state.sync_widget(f"{key}.{p}", which, t)
    errors = st.session_state.get(f"_errors_{which}", {})
    if errors:
        st.error(f"Setup {which} unchanged: {len(errors)} value{'s' if len(errors) > 1 else ''} "
                 f"rejected (see below); the fields show setup {which} as it is.")
    with st.form(f"{key}_form", border=False):
        field(st, key, which, "name", TEXTS["name"])
        for title, fields in SECTIONS.items():
            st.subheader(title, divider="gray")
            if title.startswith("Machine"):
                derived(s)
            if title == "Engine":
                field(st, key, which, "engine.curve", TEXTS["engine.curve"],
                      "Full-throttle power at each engine speed, straight lines in between (thesis Table 1).")
                st.caption(ABOVE_LAST_POINT)
            if title == "Tyres":
                c = st.columns(2)
                field(c[0], key, which, "tyres.front", TEXTS["tyres.front"], "Such as 120/70 ZR17.")
                field(c[1], key, which, "tyres.rear", TEXTS["tyres.rear"], "Such as 180/55 ZR17.")
            if title == "Transmission":
                field(st, key, which, "transmission.gears", TEXTS["transmission.gears"])
            for i, fld in enumerate(fields):
                if i % 4 == 0:      # one row of columns per four fields: a narrow window stacks them in order
                    cols = st.columns(4)
                md = metadata(fld.path)
                helptext = f"Allowed {allowed_text(md, fld)}.{fld.note}"
                field(cols[i % 4], key, which, fld.path, fld.text(), helptext)
            if title == "Engine":
                peak = max(s.engine.powers)
                st.caption(f"Peak power {peak / CV:.1f} CV ({peak / 1000:.1f} kW) at "
                           f"{s.engine.speeds[s.engine.powers.index(peak)] / RPM:.0f} rpm.")
                page.chart(power_curve_figure(s.engine, f"Setup {which}: full-throttle power and torque"),
                           key=f"set_curve_{which}")
        st.form_submit_button(f"Apply to setup {which}", type="primary", on_click=submit, args=(which,))
    if msg := st.session_state.pop(f"_applied_{which}", None):
        st.success(msg)


def derived(s: Setup) -> None:
    """The consistent machine's figures (motodyn_core.machine.mass_properties), read-only."""
    mp = mass_properties(s)
    st.caption("The whole machine as every corrected model sees it (derived from the rear frame, the front "
               "assembly and the tyre codes; not editable):")
    st.markdown(f"total mass **{mp.mass:.1f} kg** · centre of gravity **{mp.cg_height:.3f} m** high and "
                f"**{mp.cg_from_rear:.3f} m** ahead of the rear contact · wheel radii front "
                f"**{mp.front_wheel_radius:.4f} m**, rear **{mp.rear_wheel_radius:.4f} m**")


def load_upload(which: str) -> None:
    up = st.session_state.get(f"upload_{which}")
    if up is None:
        return
    try:
        data = up.getvalue()
        state.put(which, setup_from_json(data))
    except ValidationError as exc:
        state.flash(f"{up.name} was not loaded into setup {which}: {friendly(str(exc))}")
    else:
        st.session_state.pop(f"_errors_{which}", None)
        st.session_state[f"_loaded_{which}"] = f"{up.name} loaded into setup {which}."


# The selected tab is kept across reruns (on_change): applying setup B's form stays on tab B.
tabs = st.tabs([f"Setup {w}" for w in state.WHICH], key="setups_tab", on_change="rerun")
for tab, which in zip(tabs, state.WHICH):
    with tab:
        st.caption(f"**{state.get(which).name}**")
        b1, b2, b3 = st.columns(3)
        other = "B" if which == "A" else "A"
        if b1.button(f"Copy {other} into {which}", key=f"copy_{which}"):
            state.put(which, state.get(other))
            st.session_state.pop(f"_errors_{which}", None)
            st.rerun()
        if b2.button(f"Reset {which} to the Ducati 848", key=f"reset_{which}"):
            state.put(which, ducati_848())
            st.session_state.pop(f"_errors_{which}", None)
            st.rerun()
        b3.download_button(f"Download setup {which} (JSON)", setup_to_json(state.get(which)),
                           file_name=f"motodyn_setup_{which}_{page.slug(state.get(which).name)}.json",
                           mime="application/json", key=f"json_{which}")
        st.file_uploader(f"Load a setup JSON into {which}", type=["json"], key=f"upload_{which}",
                         on_change=load_upload, args=(which,))
        if msg := st.session_state.pop(f"_loaded_{which}", None):
            st.success(msg)
        form(which)

st.subheader("Share")
st.caption("This page's address holds both setups; copy it from the address bar, or append this to the "
           "dashboard's address:")
st.code(f"?a={state.encode_setup(state.get('A'))}&b={state.encode_setup(state.get('B'))}", language=None)
