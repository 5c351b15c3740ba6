"""Home: what motodyn does, the active setups, links to the pages."""

import streamlit as st

from motodyn_core import mass_properties
from motodyn_core.setup import RPM
from motodyn_ui import page, state

page.header("motodyn", "A motorcycle dynamics lab: the models of the thesis *Analysis of dynamic handling of one "
                       "motorcycle using simulations tools*, as published and corrected.")

st.markdown(
    "Change a motorcycle's setup with sliders and see what it does to acceleration, wheelies, cornering "
    "loads and handlebar torque. Every page can overlay **setup B** on **setup A** (sidebar), and every "
    "result downloads as CSV. The default machine is the thesis's **Ducati 848**.")

cols = st.columns(2)
for col, which in zip(cols, state.WHICH):
    s = state.get(which)
    mp = mass_properties(s)
    tr = s.transmission
    col.subheader(f"Setup {which}: {s.name}")
    col.markdown(
        f"- mass {mp.mass:.1f} kg with rider, wheelbase {s.vehicle.wheelbase:.3f} m, centre of gravity "
        f"{mp.cg_height:.3f} m high and {mp.cg_from_rear:.3f} m ahead of the rear contact\n"
        f"- sprockets {tr.front_sprocket}/{tr.rear_sprocket}, primary {tr.primary_ratio:.2f}, "
        f"{len(tr.gears)} gears, rev limit {s.engine.rev_limit / RPM:.0f} rpm\n"
        f"- tyres {s.tyres.front} / {s.tyres.rear}")

st.subheader("Pages")
st.page_link("pages/tyre.py", label="Tyre calculator: size code to dimensions (thesis 1.1)")
st.page_link("pages/acceleration.py", label="Acceleration: Figures 20 and 21, launch metrics (1.2-1.8)")
st.page_link("pages/gearing.py", label="Gearing: speed and thrust per gear, sprocket changes and grids")
st.page_link("pages/cornering.py", label="Cornering: Figures 26-33, roll and steer sweeps (2.1-2.3)")
st.page_link("pages/stability.py", label="Stability: weave, wobble and capsize against speed, a push on the bar")
st.page_link("pages/braking.py", label="Braking: deceleration, distance and tyre loads, both brakes and front only")
st.page_link("pages/laptime.py", label="Lap time: real circuits, speed and time along the lap, the g-g diagram")
st.page_link("pages/setups.py", label="Setups A and B: edit every value, JSON download and upload, links")
st.page_link("pages/errata.py", label="Thesis errata: as published next to corrected")
