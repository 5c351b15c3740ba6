"""Braking: a straight-line stop from a chosen speed (issue 13), both brakes and front brake only, A and B."""

import streamlit as st

from motodyn_core import ValidationError
from motodyn_core.braking import BrakeOptions, brake
from motodyn_core.tables import KMH, brake_columns
from motodyn_ui import figures_lap, page, plot, state

page.header("Braking", "As hard as the tyres allow, in a straight line on a flat road: both brakes with an ideal "
                       "balance, or the front brake alone; limited by grip or by the rear wheel lifting (stoppie). "
                       "Drag and rolling resistance help (docs/model/laptime.md, section 2).")
which = state.edit_target()
v = state.value

# Charts first (see motodyn_ui.page): the controls' values are read here, the controls drawn after the
# chart into the container above it; each control takes the key read (and kept) here.
controls = st.container()
notes = st.container()
from_kmh, to_kmh = v("brake_from", 100.0), v("brake_to", 0.0)
front_too, mu, engine = v("brake_front_only", True), v("brake_mu", 1.2), v("brake_engine", False)


def run_stops():
    if to_kmh >= from_kmh:
        raise ValidationError(f"the speed to brake down to ({to_kmh:g} km/h) must be below the start speed "
                              f"({from_kmh:g} km/h)", field="to_speed", value=to_kmh, unit="km/h",
                              allowed=f"0 to below {from_kmh:g} km/h")
    options = BrakeOptions(friction_coefficient=mu, engine_braking=engine)
    return {(lab, front): brake(s, from_kmh * KMH, to_kmh * KMH, front, options)
            for lab, s in page.setups_in_view().items() for front in ((False, True) if front_too else (False,))}


runs = page.compute_or_last("braking", run_stops, "Cannot brake like this")
if runs:
    names = [state.get(lab).name for lab in dict.fromkeys(lab for lab, _ in runs)]
    page.chart(plot.named(figures_lap.braking_figure(runs), f"braking-from-{from_kmh:g}-kmh", names, "corrected"),
               key="brake_fig")

with controls:
    c1, c2, c3, c4 = st.columns(4)
    c1.slider("From speed, km/h", 20.0, 300.0, step=5.0, key="brake_from")
    c1.slider("Down to speed, km/h", 0.0, 280.0, step=5.0, key="brake_to",
              help="0 for a stop to rest; must be below the start speed")
    c2.slider("Friction coefficient μ", 0.3, 1.6, step=0.05, key="brake_mu")
    c2.checkbox("Also the front brake alone", key="brake_front_only")
    c2.checkbox("Engine braking", key="brake_engine",
                help="A closed-throttle drag torque of 25 N m at the crankshaft through the gear in use. It changes "
                     "only front-brake-only stops: with both brakes the tyres' grip is already all used.")
    with c3:
        state.bound(st.slider, f"Rear frame CG height, m ({which})", "chassis.rear_cg_height", key="brake_cgh",
                    min_value=0.4, max_value=0.9, step=0.005, format="%.3f")
        state.bound(st.slider, f"Rear frame CG ahead of rear contact, m ({which})", "chassis.rear_cg_from_rear",
                    key="brake_cgb", min_value=0.4, max_value=1.0, step=0.005, format="%.3f")
    with c4:
        state.bound(st.slider, f"Wheelbase, m ({which})", "vehicle.wheelbase", key="brake_wheelbase",
                    min_value=1.2, max_value=1.7, step=0.005, format="%.3f")
        state.bound(st.slider, f"Rear frame with rider, kg ({which})", "chassis.rear_mass", key="brake_mass",
                    min_value=150.0, max_value=400.0, step=1.0)

if runs:
    labels = sorted({lab for lab, _ in runs})
    records = {lab: figures_lap.braking_record(runs[(lab, False)], runs.get((lab, True))) for lab in labels}
    with notes:
        st.caption("Solid: both brakes; dotted: the front brake alone. Without drag and rolling resistance the "
                   "distance is V²/(2a) and the time V/a; here both help, so the stop is a little shorter.")
    st.subheader("Stops")
    # st.table: the browser re-renders a small HTML table faster than a data grid (measured).
    st.table(page.compare_table(records))
    for (lab, front), run in runs.items():
        tag = "front-only" if front else "both"
        page.csv_download(f"Download stop {lab}, {'front brake only' if front else 'both brakes'} (CSV)",
                          lambda run=run: brake_columns(run), what="braking", variant=tag,
                          setup_name=state.get(lab).name, key=f"brake_csv_{lab}_{tag}")
