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
v = state.value

# Charts first (see motodyn_ui.page): the controls' values are read here; the controls are drawn after
# the charts, into the container above them.
# Each control below takes the key whose value (and default) was read, and kept, above.
controls = st.container()
# The chart takes the page's width (beside the metrics it had 326 px at 800 px); the metrics follow it.
right, left = st.container(), st.container()
variant = v("acc_variant", "corrected")
gear = state.value_in_range("acc_gear", 1 if variant == "corrected" else 4,
                            1, len(state.get(which).transmission.gears))
shown = v("acc_options", False)


def option(key: str, default):
    """A launch or shift option: its widget's value when the options are shown, else as kept."""
    return v(key, default) if shown else state.remembered(key, default)


clutch, launch = option("acc_clutch", True), option("acc_launch", 8000)
rev, losses = option("acc_rev", True), option("acc_losses", True)
shifting, best = option("acc_shift", True), option("acc_best", True)
shift_rpm, shift_time = option("acc_shift_rpm", 10500), option("acc_shift_time", 0.1)
traction, mu = option("acc_traction", True), option("acc_mu", 1.2)
wheelie, consistent = option("acc_wheelie", True), option("acc_consistent", True)


def run_all():
    options = AccelerationOptions(clutch_launch=clutch, launch_speed=launch * RPM, shifting=shifting,
                                  shift_speed=None if best else shift_rpm * RPM, shift_time=shift_time,
                                  traction_limit=traction, friction_coefficient=mu, wheelie_limit=wheelie,
                                  rev_limiter=rev, driveline_losses=losses, consistent_loads=consistent,
                                  start_gear=gear)
    setups = page.setups_in_view()
    return options, setups, {lab: cached.acceleration(s, variant, gear, options) for lab, s in setups.items()}


computed = page.compute_or_last("acceleration", run_all, "Cannot run this setup")
VIEWS = ["Figure 20: the six outputs", "Figure 21: the same run in two gears", "B - A: time difference"]


def names(runs: dict) -> list:
    return [r.setup_name for r in runs.values()]


if computed:
    options, setups, results = computed
    runs = {lab: r for lab, (r, _) in results.items()}
    with right:
        # One chart at a time: the browser's drawing of each chart, not the physics, sets the latency.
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
        for lab, run in runs.items():
            for note in figures.published_flags(run, setups[lab]):
                flags.warning(f"Setup {lab}, as published: {note}", icon=":material/warning:")

with controls:
    plot.edit_b_note(which)
    c1, c2, c3, c4 = st.columns(4)
    c1.radio("Model", ["corrected", "published"], key="acc_variant",
             format_func={"corrected": "corrected", "published": "as published"}.get)
    c1.slider("Gear (start gear when shifting)", 1, len(state.get(which).transmission.gears), key="acc_gear")
    with c2:
        state.bound(st.slider, f"Front sprocket ({which})", "transmission.front_sprocket", key="acc_front",
                    to_ui=int, to_si=int, **figures.slider_range("transmission.front_sprocket"))
        state.bound(st.slider, f"Rear sprocket ({which})", "transmission.rear_sprocket", key="acc_rear",
                    to_ui=int, to_si=int, **figures.slider_range("transmission.rear_sprocket"))
        state.bound(st.slider, f"Primary ratio ({which})", "transmission.primary_ratio", key="acc_primary",
                    **figures.slider_range("transmission.primary_ratio"))
    # The corrected model's machine is the chassis's bodies; the published one keeps Table 5's point mass.
    pub = variant == "published"
    sec, sfx = ("published", "_pub") if pub else ("chassis", "")
    mass, cgh, cgb = (f"{sec}.{f}" for f in (("mass", "cg_height", "cg_from_rear") if pub else
                                             ("rear_mass", "rear_cg_height", "rear_cg_from_rear")))
    with c3:
        state.bound(st.slider, f"{'Mass with rider (Table 5)' if pub else 'Rear frame with rider'}, kg ({which})",
                    mass, key="acc_mass" + sfx, **figures.slider_range(mass))
        state.bound(st.slider, f"Drag area C_D*A, m² ({which})", "vehicle.drag_area", key="acc_cda",
                    **figures.slider_range("vehicle.drag_area"))
    with c4:
        state.bound(st.slider, f"{'CG height (Table 5)' if pub else 'Rear frame CG height'}, m ({which})",
                    cgh, key="acc_cgh" + sfx, **figures.slider_range(cgh), format="%.3f")
        state.bound(st.slider, f"{'CG' if pub else 'Rear frame CG'} ahead of rear contact, m ({which})",
                    cgb, key="acc_cgb" + sfx, **figures.slider_range(cgb), format="%.3f")
    body = rectilinear_body(state.get(which), variant)
    st.caption(f"Setup {which} as the {'as-published' if pub else 'corrected'} model sees it ({body.source}): "
               f"{body.mass:.1f} kg, centre of gravity {body.cg_height:.3f} m high and {body.cg_from_rear:.3f} m "
               f"ahead of the rear contact, rolling radius {body.rolling_radius:.4f} m.")
    # Drawn on demand: a dozen hidden widgets would still be redrawn on every slider move.
    st.toggle("Launch and shift options (corrected model)", key="acc_options")
    if shown:
        o1, o2, o3 = st.columns(3)
        o1.checkbox("Clutch-slip launch", key="acc_clutch")
        o1.slider("Launch rpm", 3000, 10500, step=100, key="acc_launch", disabled=not clutch)
        o1.checkbox("Rev limiter", key="acc_rev")
        o1.checkbox("Driveline losses", key="acc_losses")
        o2.checkbox("Shift up through the gears", key="acc_shift")
        o2.checkbox("Shift at the best-thrust point", key="acc_best", disabled=not shifting)
        o2.slider("Shift rpm", 6000, 11000, step=100, key="acc_shift_rpm", disabled=not shifting or best)
        o2.slider("Shift time, s", 0.0, 0.5, step=0.01, key="acc_shift_time")
        o3.checkbox("Traction limit", key="acc_traction")
        o3.slider("Friction coefficient μ", 0.3, 1.6, step=0.05, key="acc_mu", disabled=not traction)
        o3.checkbox("Rider keeps the front wheel down", key="acc_wheelie")
        o3.checkbox("Loads consistent with f_w", key="acc_consistent")

if computed:
    labels = {"top_speed_kmh": "top speed (km/h)", "top_speed_gear": "top speed gear",
              "top_speed_rpm": "rpm at top speed", "top_speed_limit": "top speed limited by",
              "max_speed_kmh": "max speed in run (km/h)", "time_0_100_s": "0-100 km/h (s)",
              "time_0_200_s": "0-200 km/h (s)", "eighth_mile_s": "1/8 mile (s)",
              "eighth_mile_trap_kmh": "1/8 mile trap (km/h)", "quarter_mile_s": "1/4 mile (s)",
              "quarter_mile_trap_kmh": "1/4 mile trap (km/h)", "wheelie_time_s": "front wheel up (s)"}
    with left:
        st.subheader("Metrics")
        st.table(page.compare_table({lab: metrics_record(m) for lab, (_, m) in results.items()}, labels))
        for lab, run in runs.items():
            page.csv_download(f"Download run {lab} (CSV)", lambda run=run: acceleration_columns(run),
                              what="acceleration", variant=run.variant, setup_name=run.setup_name,
                              key=f"acc_csv_{lab}")
