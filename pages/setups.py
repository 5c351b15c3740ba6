"""Setups A and B: every value, copy and reset, JSON download and upload, a shareable link."""

import dataclasses
import math

import streamlit as st

from motodyn_core import Setup, ValidationError, ducati_848, setup_from_json, setup_to_json
from motodyn_core.setup import CV, RPM
from motodyn_ui import page, state

page.header("Setups A and B", "Edit every value of either setup. Changes are validated as a whole: a rejected "
                              "change leaves the setup as it was. The page's address always carries both setups.")

# Display conversions for fields whose SI unit people do not use (rad -> deg, rad/s -> rpm).
SHOWN = {"chassis.caster": ("deg", math.degrees, math.radians),
         "chassis.steering_lock": ("deg", math.degrees, math.radians),
         "engine.rev_limit": ("rpm", lambda w: w / RPM, lambda r: r * RPM)}
SECTIONS = ("vehicle", "chassis", "transmission", "engine", "published")


def number_fields(section_obj):
    for f in dataclasses.fields(section_obj):
        if "unit" in f.metadata:
            yield f


def form(which: str) -> None:
    s = state.get(which)
    key = f"set_{which}"
    with st.form(f"{key}_form"):
        state.sync_widget(f"{key}.name", which, s.name)
        st.text_input("Name", key=f"{key}.name")
        cols = st.columns(len(SECTIONS))
        for col, sec in zip(cols, SECTIONS):
            col.markdown(f"**{sec}**")
            for f in number_fields(getattr(s, sec)):
                path = f"{sec}.{f.name}"
                unit, to_ui, _ = SHOWN.get(path, (f.metadata["unit"], lambda x: x, None))
                val = to_ui(getattr(getattr(s, sec), f.name))
                wkey = f"{key}.{path}"
                state.sync_widget(wkey, which, int(val) if f.metadata["integer"] else float(val))
                col.number_input(f"{f.name.replace('_', ' ')} [{unit}]" if unit else f.name.replace("_", " "),
                                 key=wkey, help=f.metadata["doc"], format=None if f.metadata["integer"] else "%.6g",
                                 step=1 if f.metadata["integer"] else None)
        t = st.columns(4)
        state.sync_widget(f"{key}.front", which, s.tyres.front)
        state.sync_widget(f"{key}.rear", which, s.tyres.rear)
        state.sync_widget(f"{key}.gears", which, ", ".join(f"{a}/{b}" for a, b in s.transmission.gears))
        state.sync_widget(f"{key}.curve", which, ", ".join(f"{w / RPM:.0f}:{p / CV:.4g}"
                                                          for w, p in zip(s.engine.speeds, s.engine.powers)))
        t[0].text_input("Front tyre", key=f"{key}.front")
        t[1].text_input("Rear tyre", key=f"{key}.rear")
        t[2].text_input("Gears (driven/driving teeth, first gear first)", key=f"{key}.gears")
        t[3].text_input("Power curve (rpm:CV, ...)", key=f"{key}.curve")
        peak = max(s.engine.powers)
        st.caption(f"Peak power {peak / CV:.1f} CV ({peak / 1000:.1f} kW) at "
                   f"{s.engine.speeds[s.engine.powers.index(peak)] / RPM:.0f} rpm.")
        if st.form_submit_button(f"Apply to setup {which}"):
            try:
                state.put(which, from_form(key, s), from_widget=True)   # the form already shows it
            except ValidationError as exc:
                st.error(f"Setup {which} unchanged: {exc}")
            else:
                st.session_state["_loaded"] = f"Setup {which} updated."
                st.rerun()   # the sidebar shows the setups' names


def pairs(text: str, sep: str, what: str) -> list[list[float]]:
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
            raise ValidationError(f"{what}: {item!r} is not written as a{sep}b") from None
    return out


def from_form(key: str, s: Setup) -> Setup:
    d = s.to_dict()
    d["name"] = st.session_state[f"{key}.name"]
    for sec in SECTIONS:
        for f in number_fields(getattr(s, sec)):
            path = f"{sec}.{f.name}"
            val = st.session_state[f"{key}.{path}"]
            if val is None:
                raise ValidationError(f"{path} is empty")
            d[sec][f.name] = SHOWN[path][2](val) if path in SHOWN else val
    d["tyres"] = {"front": st.session_state[f"{key}.front"], "rear": st.session_state[f"{key}.rear"]}
    d["transmission"]["gears"] = [[int(a), int(b)] if a == int(a) and b == int(b) else [a, b]
                                  for a, b in pairs(st.session_state[f"{key}.gears"], "/", "gears")]
    curve = pairs(st.session_state[f"{key}.curve"], ":", "power curve")
    d["engine"]["speeds"] = [w * RPM for w, _ in curve]
    d["engine"]["powers"] = [p * CV for _, p in curve]
    return Setup.from_dict(d)


def load_upload(which: str) -> None:
    up = st.session_state.get(f"upload_{which}")
    if up is None:
        return
    try:
        data = up.getvalue()
        state.put(which, setup_from_json(data))
    except ValidationError as exc:
        state.flash(f"{up.name} was not loaded into setup {which}: {exc}")
    else:
        st.session_state["_loaded"] = f"{up.name} loaded into setup {which}."

tabs = st.tabs([f"Setup {w}: {state.get(w).name}" for w in state.WHICH])
for tab, which in zip(tabs, state.WHICH):
    with tab:
        form(which)
        b1, b2, b3 = st.columns(3)
        other = "B" if which == "A" else "A"
        if b1.button(f"Copy {other} into {which}", key=f"copy_{which}"):
            state.put(which, state.get(other))
            st.rerun()
        if b2.button(f"Reset {which} to the Ducati 848", key=f"reset_{which}"):
            state.put(which, ducati_848())
            st.rerun()
        b3.download_button(f"Download setup {which} (JSON)", setup_to_json(state.get(which)),
                           file_name=f"motodyn_setup_{page.slug(state.get(which).name)}.json",
                           mime="application/json", key=f"json_{which}")
        st.file_uploader(f"Load a setup JSON into {which}", type=["json"], key=f"upload_{which}",
                         on_change=load_upload, args=(which,))
if msg := st.session_state.pop("_loaded", None):
    st.success(msg)

st.subheader("Share")
st.caption("This page's address holds both setups; copy it from the address bar, or append this to the "
           "dashboard's address:")
st.code(f"?a={state.encode_setup(state.get('A'))}&b={state.encode_setup(state.get('B'))}", language=None)
