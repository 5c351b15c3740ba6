"""Acceleration: the rectilinear model (thesis 1.2-1.8), Figures 20 and 21, launch metrics."""

import dataclasses

import streamlit as st

from motodyn_core.machine import rectilinear_body
from motodyn_core.rectilinear import AccelerationOptions
from motodyn_core.setup import RPM
from motodyn_core.tables import acceleration_columns, metrics_record
from motodyn_ui import cached, figures, page, plot, state

page.header("Acceleration", "Full throttle from rest on a flat road. *Corrected* adds clutch launch, traction "
                            "and wheelie limits, rev limiter, shifts and driveline losses; *as published* is the "
                            "thesis's Simulink model in one gear.")
which = state.edit_target()
k, v = state.kept, state.value
# The controls sit outside the fragments; a slider reruns only the run's fragment (and, for a setup's
# field, the caption of the machine the model sees), not the page (state.rerun_only). The model, the
# options' switch and their check boxes rerun the page: they change which controls are shown or enabled.
RUN, BODY = "acceleration_run", "acceleration_body"
VIEWS = ["Figure 20: the six outputs", "Figure 21: the same run in two gears", "B - A: time difference"]
LABELS = {"top_speed_kmh": "top speed (km/h)", "top_speed_gear": "top speed gear",
          "top_speed_rpm": "rpm at top speed", "top_speed_limit": "top speed limited by",
          "max_speed_kmh": "max speed in run (km/h)", "time_0_100_s": "0-100 km/h (s)",
          "time_0_200_s": "0-200 km/h (s)", "eighth_mile_s": "1/8 mile (s)",
          "eighth_mile_trap_kmh": "1/8 mile trap (km/h)", "quarter_mile_s": "1/4 mile (s)",
          "quarter_mile_trap_kmh": "1/4 mile trap (km/h)", "wheelie_time_s": "front wheel up (s)"}


def option(key: str, default):
    """A launch or shift option: its widget's value when the options are shown, else as kept."""
    return v(key, default) if v("acc_options", False) else state.remembered(key, default)


def options_now(gear: int) -> AccelerationOptions:
    """The launch and shift options as the controls (shown or kept) set them, from ``gear``."""
    return AccelerationOptions(clutch_launch=option("acc_clutch", True), launch_speed=option("acc_launch", 8000) * RPM,
                               shifting=option("acc_shift", True),
                               shift_speed=None if option("acc_best", True) else option("acc_shift_rpm", 10500) * RPM,
                               shift_time=option("acc_shift_time", 0.1), traction_limit=option("acc_traction", True),
                               friction_coefficient=option("acc_mu", 1.2), wheelie_limit=option("acc_wheelie", True),
                               rev_limiter=option("acc_rev", True), driveline_losses=option("acc_losses", True),
                               consistent_loads=option("acc_consistent", True), start_gear=gear)


def names(runs: dict) -> list:
    return [r.setup_name for r in runs.values()]


@st.fragment(key=RUN)
def run():
    """The run of A (and B): the chosen chart, the published model's flags, the metrics and the CSVs."""
    variant = v("acc_variant", "corrected")
    gear = v("acc_gear", 1)

    def run_all():
        options = options_now(gear)
        setups = page.setups_in_view()
        return options, setups, {lab: cached.acceleration(s, variant, gear, options) for lab, s in setups.items()}

    computed = page.compute_or_last("acceleration", run_all, "Cannot run this setup")
    if not computed:
        return
    options, setups, results = computed
    runs = {lab: r for lab, (r, _) in results.items()}
    # One chart at a time: the browser's drawing of each chart, not the physics, sets the latency.
    # The chart takes the page's width (beside the metrics it had 326 px at 800 px); the metrics follow it.
    above, flags = st.container(), st.container()
    view = v("acc_view", VIEWS[0])
    if view == VIEWS[0]:
        page.chart(plot.named(figures.acceleration_figure(runs), "acceleration-figure-20", names(runs), variant),
                   key="acc_fig20")
    elif view == VIEWS[1]:
        gear2 = state.value_in_range("acc_gear2", 2, 1, len(setups["A"].transmission.gears))
        single = dataclasses.replace(options, shifting=False)
        pair = page.compute_or_last("two_gears", lambda: {
            f"{'' if lab == 'A' else 'B: '}gear {g}":
                cached.acceleration(s, variant, g, dataclasses.replace(single, start_gear=g))[0]
            for lab, s in setups.items() for g in dict.fromkeys([gear, gear2])}, "Cannot run the two gears")
        if pair:
            page.chart(plot.named(figures.two_gears_figure(pair), "acceleration-figure-21", names(runs),
                                  variant), key="acc_fig21")
        st.caption("Figure 21 runs each setup in each gear without shifting; one colour per gear, setup B "
                   "dashed.")
    elif "B" in runs:
        page.chart(plot.named(figures.difference_figure(runs), "acceleration-b-minus-a", names(runs), variant),
                   key="acc_diff")
        st.caption("Time B needs to cover each distance, and to reach each speed, minus the time A needs: "
                   "above zero B is behind.")
    else:
        st.info("B - A needs setup B on the charts: turn on **Overlay setup B on A** in the sidebar.")
    above.radio("Chart", VIEWS, horizontal=True, key="acc_view", label_visibility="collapsed")
    if view == VIEWS[1]:
        above.slider("Compare with gear", 1, len(setups["A"].transmission.gears), key="acc_gear2")
    for lab, r in runs.items():
        for note in figures.published_flags(r, setups[lab]):
            flags.warning(f"Setup {lab}, as published: {note}", icon=":material/warning:")

    st.subheader("Metrics")
    st.table(page.compare_table({lab: metrics_record(m) for lab, (_, m) in results.items()}, LABELS))
    for lab, r in runs.items():
        page.csv_download(f"Download run {lab} (CSV)", lambda r=r: acceleration_columns(r),
                          what="acceleration", variant=r.variant, setup_name=r.setup_name, key=f"acc_csv_{lab}")


@st.fragment(key=BODY)
def body_caption():
    """The edited setup as the chosen model sees it: mass, CG and rolling radius."""
    variant = v("acc_variant", "corrected")
    body = rectilinear_body(state.get(which), variant)
    st.caption(f"Setup {which} as the {'as-published' if variant == 'published' else 'corrected'} model sees it "
               f"({body.source}): {body.mass:.1f} kg, centre of gravity {body.cg_height:.3f} m high and "
               f"{body.cg_from_rear:.3f} m ahead of the rear contact, rolling radius {body.rolling_radius:.4f} m.")


variant = v("acc_variant", "corrected")
# Before the slider: a start gear kept from a setup with more gears comes into this one's range.
state.value_in_range("acc_gear", 1 if variant == "corrected" else 4, 1, len(state.get(which).transmission.gears))
plot.edit_b_note(which)
c1, c2, c3, c4 = st.columns(4)
c1.radio("Model", ["corrected", "published"], key="acc_variant",
         format_func={"corrected": "corrected", "published": "as published"}.get)
c1.slider("Gear (start gear when shifting)", 1, len(state.get(which).transmission.gears), key="acc_gear",
          **state.reruns(RUN))
edits = (RUN, BODY)
with c2:
    state.bound(st.slider, f"Front sprocket ({which})", "transmission.front_sprocket", key="acc_front",
                reruns=edits, to_ui=int, to_si=int, **figures.slider_range("transmission.front_sprocket"))
    state.bound(st.slider, f"Rear sprocket ({which})", "transmission.rear_sprocket", key="acc_rear",
                reruns=edits, to_ui=int, to_si=int, **figures.slider_range("transmission.rear_sprocket"))
    state.bound(st.slider, f"Primary ratio ({which})", "transmission.primary_ratio", key="acc_primary",
                reruns=edits, **figures.slider_range("transmission.primary_ratio"))
# The corrected model's machine is the chassis's bodies; the published one keeps Table 5's point mass.
pub = variant == "published"
sec, sfx = ("published", "_pub") if pub else ("chassis", "")
mass, cgh, cgb = (f"{sec}.{f}" for f in (("mass", "cg_height", "cg_from_rear") if pub else
                                         ("rear_mass", "rear_cg_height", "rear_cg_from_rear")))
with c3:
    state.bound(st.slider, f"{'Mass with rider (Table 5)' if pub else 'Rear frame with rider'}, kg ({which})",
                mass, key="acc_mass" + sfx, reruns=edits, **figures.slider_range(mass))
    state.bound(st.slider, f"Drag area C_D*A, m² ({which})", "vehicle.drag_area", key="acc_cda", reruns=edits,
                **figures.slider_range("vehicle.drag_area"))
with c4:
    state.bound(st.slider, f"{'CG height (Table 5)' if pub else 'Rear frame CG height'}, m ({which})",
                cgh, key="acc_cgh" + sfx, reruns=edits, **figures.slider_range(cgh), format="%.3f")
    state.bound(st.slider, f"{'CG' if pub else 'Rear frame CG'} ahead of rear contact, m ({which})",
                cgb, key="acc_cgb" + sfx, reruns=edits, **figures.slider_range(cgb), format="%.3f")
body_caption()
# Drawn on demand: a dozen hidden widgets would still be redrawn on every slider move.
shown = st.toggle("Launch and shift options (corrected model)", key=k("acc_options", False))
if shown:
    clutch, shifting = v("acc_clutch", True), v("acc_shift", True)
    best, traction = v("acc_best", True), v("acc_traction", True)
    o1, o2, o3 = st.columns(3)
    o1.checkbox("Clutch-slip launch", key="acc_clutch")
    o1.slider("Launch rpm", 3000, 10500, step=100, key=k("acc_launch", 8000), disabled=not clutch,
              **state.reruns(RUN))
    o1.checkbox("Rev limiter", key=k("acc_rev", True), **state.reruns(RUN))
    o1.checkbox("Driveline losses", key=k("acc_losses", True), **state.reruns(RUN))
    o2.checkbox("Shift up through the gears", key="acc_shift")
    o2.checkbox("Shift at the best-thrust point", key="acc_best", disabled=not shifting)
    o2.slider("Shift rpm", 6000, 11000, step=100, key=k("acc_shift_rpm", 10500), disabled=not shifting or best,
              **state.reruns(RUN))
    o2.slider("Shift time, s", 0.0, 0.5, step=0.01, key=k("acc_shift_time", 0.1), **state.reruns(RUN))
    o3.checkbox("Traction limit", key="acc_traction")
    o3.slider("Friction coefficient μ", 0.3, 1.6, step=0.05, key=k("acc_mu", 1.2), disabled=not traction,
              **state.reruns(RUN))
    o3.checkbox("Rider keeps the front wheel down", key=k("acc_wheelie", True), **state.reruns(RUN))
    o3.checkbox("Loads consistent with f_w", key=k("acc_consistent", True), **state.reruns(RUN))
run()
