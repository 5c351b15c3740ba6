"""Cornering: steady turning (thesis 2.1-2.3), Figures 26-33, roll and steer sweeps."""

import math

import numpy as np
import streamlit as st

from motodyn_core.tables import turning_columns
from motodyn_core import mass_properties
from motodyn_core.turning import combined_cg_offset, roll_angle
from motodyn_ui import cached, figures, page, state

page.header("Cornering", "Steady turn at a chosen roll and steering angle. *Corrected* fixes the errata of "
                         "steadyturning.m (see Thesis errata); *as published* reproduces the thesis's figures.")
which = state.edit_target()
k, v = state.kept, state.value
deg = (lambda si: round(math.degrees(si), 2), math.radians)
VIEWS = ["Figures 29 and 33: radius, speed and handlebar torque", "Figures 31 and 32: tyre forces and thrust"]

# Charts first (see motodyn_ui.page): the controls' values are read here, the controls drawn above the charts.
# Each of those controls takes the key whose value (and default) was read, and kept, here.
controls, notes = st.container(), st.container()
variant, roll, steer = v("turn_variant", "corrected"), v("turn_roll", 30.0), v("turn_steer", (1.3, 12.5))
view = v("turn_view", VIEWS[0])
steers = tuple(np.radians(np.linspace(steer[0], steer[1], 120)))
results = {lab: cached.turning(s, variant, (math.radians(roll),), steers) for lab, s in page.setups_in_view().items()}
if view == VIEWS[0]:
    page.chart(figures.turn_figure(results), key="turn_fig29_33")
else:
    a, b = st.columns(2)
    page.chart(figures.tyre_forces_figure(results), key="turn_fig31", where=a)
    page.chart(figures.thrust_steer_figure(results), key="turn_fig32", where=b)

with controls:
    c1, c2, c3 = st.columns(3)
    c1.radio("Model", ["corrected", "published"], key="turn_variant",
             format_func={"corrected": "corrected", "published": "as published"}.get)
    c1.slider("Roll angle (deg)", 5.0, 75.0, step=0.5, key="turn_roll")
    c2.slider("Steering angle sweep (deg)", 0.5, 30.0, step=0.1, key="turn_steer")
    with c2:
        state.bound(st.slider, f"Caster angle, deg ({which})", "chassis.caster", key="turn_caster",
                    to_ui=deg[0], to_si=deg[1], min_value=18.0, max_value=35.0, step=0.5)
    with c3:
        state.bound(st.slider, f"Trail, m ({which})", "chassis.trail", key="turn_trail",
                    min_value=0.05, max_value=0.15, step=0.001, format="%.3f")
        state.bound(st.slider, f"Rear frame CG height h_r, m ({which})", "chassis.rear_cg_height", key="turn_cgh",
                    min_value=0.4, max_value=0.9, step=0.005, format="%.3f")
with notes:
    for lab, res in results.items():
        bad = ~np.asarray(res.valid)
        if bad.any():
            reasons = sorted(set(np.asarray(res.reason)[bad]))
            st.warning(f"Setup {lab}: {bad.sum()} of {bad.size} points have no steady turn and are left blank: "
                       + "; ".join(reasons))
    st.radio("Charts", VIEWS, horizontal=True, key="turn_view")
for lab, res in results.items():
    page.csv_download(f"Download sweep {lab} (CSV)", turning_columns(res), what="cornering", variant=variant,
                      setup_name=state.get(lab).name, key=f"turn_csv_{lab}")

st.subheader("Roll sweep")
r1, r2 = st.columns([1, 3])
rolls = r1.multiselect("Roll angles (deg)", [10, 15, 20, 25, 30, 35, 40, 45, 50, 55],
                       key=k("turn_family", [20, 30, 40, 50]))
quantity = r1.selectbox("Quantity", ["torque", "speed", "radius", "front_load", "front_lateral", "thrust"],
                        key=k("turn_family_q", "torque"))
if rolls:
    fam = cached.turning(state.get("A"), variant, tuple(np.radians(sorted(rolls))), steers)
    page.chart(figures.roll_family_figure(fam, quantity, quantity.replace("_", " ")), key="turn_family_fig",
               where=r2)

st.subheader("Roll angle, tyre width and riding style (2.3.1-2.3.2)")
s = state.get("A")
h = mass_properties(s).cg_height
q1, q2 = st.columns(2)
ideal = np.radians(np.linspace(0, 55, 56))
curves = {f"{w} mm tyre, h = {h:.3f} m": roll_angle(ideal, cg_height=h, section_radius=w / 2000)
          for w in (120, 160, 180, 200)}
curves[f"supermotard: 180 mm, h = {h + 0.15:.3f} m"] = roll_angle(ideal, cg_height=h + 0.15,
                                                                  section_radius=0.09)
page.chart(figures.roll_angle_figure(np.degrees(ideal), curves), key="turn_roll_fig", where=q1)
with q2:
    ideal_one = st.slider("Ideal roll for the turn (deg)", 5.0, 55.0, step=0.5, key=k("turn_ideal", 40.0))
    rider = st.slider("Rider mass (kg)", 40.0, 120.0, step=1.0, key=k("turn_rider", 75.0))
    shift = st.slider("Rider's lean out of the plane (m)", 0.05, 0.40, step=0.01, key=k("turn_shift", 0.20))
    styles = {"A upright": 0.0, "B leaning out": -shift / 2, "C knee down": shift / 2, "D hanging off": shift}
    rolls_style = {name: roll_angle(math.radians(ideal_one), cg_height=h, section_radius=s.section_radius,
                                    cg_offset=combined_cg_offset(mass_properties(s).mass, rider, y))
                   for name, y in styles.items()}
    page.chart(figures.riding_style_figure(rolls_style), key="turn_style_fig")
