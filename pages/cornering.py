"""Cornering: steady turning (thesis 2.1-2.3), Figures 26-33, roll and steer sweeps."""

import math

import numpy as np
import streamlit as st

from motodyn_core.tables import turning_columns
from motodyn_core import mass_properties
from motodyn_core.turning import combined_cg_offset, roll_angle
from motodyn_ui import cached, figures, page, plot, state

page.header("Cornering", "Steady turn at a chosen roll and steering angle. *Corrected* fixes the errata of "
                         "steadyturning.m (see Thesis errata); *as published* reproduces the thesis's figures.")
which = state.edit_target()
k, v = state.kept, state.value
deg = (lambda si: round(math.degrees(si), 2), math.radians)
GLOSSARY = r"""
| symbol | meaning | unit |
|---|---|---|
| φ (roll) | roll angle of the rear frame from upright | deg |
| δ (steer) | steering angle of the handlebar about the steering axis | deg |
| Δ | kinematic steering angle, on the road plane | deg |
| λ_f, λ_r | front and rear tyre sideslip angles | deg |
| ε | caster angle of the steering axis from vertical | deg |
| a | trail: ground distance from the front contact to the steering axis | m |
| h_r | height of the rear frame's centre of gravity (with rider) | m |
| h | height of the whole machine's centre of gravity | m |
| R_cr | turn radius of the rear contact point | m |
| V | forward speed of the rear contact point | km/h |
| N_f, N_r | vertical loads on the front and rear tyre | N |
| F_sf, F_sr | lateral forces of the front and rear tyre, positive towards the turn centre | N |
| S | thrust at the rear contact that holds the speed | N |
| M | handlebar torque | N m |

**Signs.** Roll and steer are positive towards the turn centre. The corrected model's handlebar
torque M is the torque the rider applies about the steering axis: positive turns the handlebar
further into the turn, negative turns it out of the turn (the rider holds the steer back). The
as-published torque is steadyturning.m's M = -(F_sf cos β - N_f sin β) a_n,
with its sign as printed.
"""
# The controls sit outside the fragments, and each reruns only the fragments that show what it changes
# (state.rerun_only): a press never redraws the other sections, nor the control itself (the browser
# already shows the value moved to). A slider of setup A changes all four, of setup B the turn alone.
TURN, SWEEP, ROLL, STYLE = "cornering_turn", "cornering_roll_sweep", "cornering_roll_angle", "cornering_style"
VIEWS = ["Figures 29 and 33: radius, speed and handlebar torque", "Figures 31 and 32: tyre forces and thrust"]


def steer_sweep(steer: tuple) -> tuple:
    """The 120 steering angles of the sweep ``(first, last)`` in degrees, in radians (a tuple, for caching)."""
    return tuple(np.radians(np.linspace(steer[0], steer[1], 120)))


def roll_angle_height() -> float:
    """Setup A's CG height for the roll angle section, to the millimetre its legends give [m].

    The curves are then what the legends say, and a caster or trail step, which moves the CG by
    hundredths of a millimetre, leaves both charts of the section as they are.
    """
    return round(mass_properties(state.get("A")).cg_height, 3)


@st.fragment(key=TURN)
def steady_turn():
    """The turn at the chosen roll over the steering sweep: notes, the view, charts and CSVs."""
    # Chart first (see motodyn_ui.page), the notes and the view's radio drawn above it afterwards.
    notes = st.container()
    variant, roll, steer = v("turn_variant", "corrected"), v("turn_roll", 30.0), v("turn_steer", (1.3, 12.5))
    view = v("turn_view", VIEWS[0])
    setups = page.setups_in_view()
    results = {lab: cached.turning(s, variant, (math.radians(roll),), steer_sweep(steer))
               for lab, s in setups.items()}
    names = [s.name for s in setups.values()]
    if view == VIEWS[0]:
        page.chart(plot.named(figures.turn_figure(results), "cornering-figures-29-33", names, variant),
                   key="turn_fig29_33")
    else:
        a, b = st.columns(2)
        page.chart(plot.named(figures.tyre_forces_figure(results), "cornering-figure-31", names, variant),
                   key="turn_fig31", where=a)
        page.chart(plot.named(figures.thrust_steer_figure(results), "cornering-figure-32", names, variant),
                   key="turn_fig32", where=b)
    with notes:
        if variant == "published" and view == VIEWS[0]:
            for lab, res in results.items():
                m = np.asarray(res.torque, dtype=float)
                if np.isfinite(m).any():
                    st.warning(f"Setup {lab}, as published: the handlebar torque reaches "
                               f"{np.nanmax(np.abs(m)):.0f} N m here. It is steadyturning.m's M: the tyre forces' "
                               "moment alone, with the front lateral force's sign reversed (errata 2 and 7 on the "
                               "Thesis errata page, which sets it beside the corrected torque).",
                               icon=":material/warning:")
        for lab, res in results.items():
            bad = ~np.asarray(res.valid)
            if bad.any():
                reasons = sorted(set(np.asarray(res.reason)[bad]))
                st.warning(f"Setup {lab}: {bad.sum()} of {bad.size} points have no steady turn and are left "
                           "blank: " + "; ".join(reasons))
        st.radio("Charts", VIEWS, horizontal=True, key="turn_view")
    for lab, res in results.items():
        page.csv_download(f"Download sweep {lab} (CSV)", turning_columns(res), what="cornering", variant=variant,
                          setup_name=state.get(lab).name, key=f"turn_csv_{lab}")


@st.fragment(key=SWEEP)
def roll_sweep():
    """Setup A's sweep at the chosen roll angles, one quantity."""
    rolls, variant = v("turn_family", [20, 30, 40, 50]), v("turn_variant", "corrected")
    if rolls:
        fam = cached.turning(state.get("A"), variant, tuple(np.radians(sorted(rolls))),
                             steer_sweep(v("turn_steer", (1.3, 12.5))))
        quantity = v("turn_family_q", "torque")
        page.chart(plot.named(figures.roll_family_figure(fam, quantity), f"cornering-roll-sweep-{quantity}",
                              [state.get("A").name], variant), key="turn_family_fig")


@st.fragment(key=ROLL)
def roll_angle_chart():
    """Thesis 2.3.1 for setup A's CG height: roll angle against tyre width."""
    h = roll_angle_height()
    # Full width each: beside each other, at 800 px with the sidebar, a chart had 180 px.
    ideal = np.radians(np.linspace(0, 55, 56))
    curves = {f"{w} mm tyre, h = {h:.3f} m": roll_angle(ideal, cg_height=h, section_radius=w / 2000)
              for w in (120, 160, 180, 200)}
    curves[f"supermotard: 180 mm, h = {h + 0.15:.3f} m"] = roll_angle(ideal, cg_height=h + 0.15,
                                                                      section_radius=0.09)
    page.chart(figures.roll_angle_figure(np.degrees(ideal), curves), key="turn_roll_fig")


@st.fragment(key=STYLE)
def riding_style_chart():
    """Thesis 2.3.2 for setup A: the roll angle of each riding style in the chosen turn."""
    s, h = state.get("A"), roll_angle_height()
    shift, rider, mass = v("turn_shift", 0.20), v("turn_rider", 75.0), mass_properties(s).mass
    styles = {"A upright": 0.0, "B leaning out": -shift / 2, "C knee down": shift / 2, "D hanging off": shift}
    rolls_style = {name: roll_angle(math.radians(v("turn_ideal", 40.0)), cg_height=h,
                                    section_radius=s.section_radius, cg_offset=combined_cg_offset(mass, rider, y))
                   for name, y in styles.items()}
    page.chart(figures.riding_style_figure(rolls_style), key="turn_style_fig")


plot.edit_b_note(which)
c1, c2, c3 = st.columns(3)
c1.radio("Model", ["corrected", "published"], key=k("turn_variant", "corrected"),
         format_func={"corrected": "corrected", "published": "as published"}.get, **state.reruns(TURN, SWEEP))
c1.slider("Roll angle (deg)", 5.0, 75.0, step=0.5, key=k("turn_roll", 30.0), **state.reruns(TURN))
c2.slider("Steering angle sweep (deg)", 0.5, 30.0, step=0.1, key=k("turn_steer", (1.3, 12.5)),
          **state.reruns(TURN, SWEEP))
edits = (TURN, SWEEP, ROLL, STYLE) if which == "A" else (TURN,)
with c2:
    state.bound(st.slider, f"Caster angle, deg ({which})", "chassis.caster", key="turn_caster",
                to_ui=deg[0], to_si=deg[1], reruns=edits, **figures.slider_range("chassis.caster"))
with c3:
    state.bound(st.slider, f"Trail, m ({which})", "chassis.trail", key="turn_trail", reruns=edits,
                **figures.slider_range("chassis.trail"), format="%.3f")
    state.bound(st.slider, f"Rear frame CG height h_r, m ({which})", "chassis.rear_cg_height",
                key="turn_cgh", reruns=edits, **figures.slider_range("chassis.rear_cg_height"), format="%.3f")
steady_turn()

st.subheader("Roll sweep")
r1, r2 = st.columns(2)   # the controls side by side, the chart under them at the page's width
r1.multiselect("Roll angles (deg)", [10, 15, 20, 25, 30, 35, 40, 45, 50, 55], key=k("turn_family", [20, 30, 40, 50]),
               **state.reruns(SWEEP))
r2.selectbox("Quantity", list(figures.ROLL_QUANTITIES), key=k("turn_family_q", "torque"),
             format_func=lambda q: "{} ({})".format(*figures.ROLL_QUANTITIES[q][:2]), **state.reruns(SWEEP))
roll_sweep()

st.subheader("Roll angle, tyre width and riding style (2.3.1-2.3.2)")
roll_angle_chart()
q1, q2, q3 = st.columns(3)
q1.slider("Ideal roll for the turn (deg)", 5.0, 55.0, step=0.5, key=k("turn_ideal", 40.0), **state.reruns(STYLE))
q2.slider("Rider mass (kg)", 40.0, 120.0, step=1.0, key=k("turn_rider", 75.0), **state.reruns(STYLE))
q3.slider("Rider's lean out of the plane (m)", 0.05, 0.40, step=0.01, key=k("turn_shift", 0.20), **state.reruns(STYLE))
riding_style_chart()

with st.expander("Symbols and sign conventions"):
    st.markdown(GLOSSARY)
