"""Stability: weave, wobble and capsize against speed, mode shapes, and the answer to a push on the bar."""

import math

import streamlit as st

from motodyn_core import ValidationError
from motodyn_core.tables import KMH, mode_shape_columns, response_columns, stability_columns
from motodyn_ui import cached_stability as cs
from motodyn_ui import figures_stability as fs
from motodyn_ui import page, plot, state

page.header("Stability", "Linear stability of the machine at constant speed: the Sharp 1971 motorcycle (8 states: "
                         "lateral, yaw, roll, steer and the tyres' lagging side forces) built from setup A or B, or "
                         "the Whipple-Carvallo benchmark bicycle (Meijaard et al. 2007) as a stability-only machine.")
which = state.edit_target()
k, v = state.kept, state.value
deg = (lambda si: round(math.degrees(si), 2), math.radians)
MACHINES = {"motorcycle": "Motorcycle: setups A and B", "bicycle": "Benchmark bicycle (no setup)"}
#: Per machine: (widget range, default) of each speed slider [km/h], and the pulse amplitude [N m].
LIMITS = {"motorcycle": dict(range=((2.0, 300.0), (5.0, 300.0)), shape=((5.0, 300.0), 100.0),
                             resp=((10.0, 300.0), 60.0), torque=((-50.0, 50.0), 10.0, 1.0)),
          "bicycle": dict(range=((0.0, 100.0), (0.0, 40.0)), shape=((0.0, 100.0), 18.0),
                          resp=((1.0, 100.0), 18.0), torque=((-5.0, 5.0), 0.5, 0.1))}
EXPLAIN = {
    "weave": "**Weave** (about 0.5-4 Hz): the whole machine yaws and rolls from side to side, the steering "
             "following, like a slow snake; unstable at walking pace, well damped at town speeds, poorly damped "
             "again at high speed, where a rider feels it as a lazy, growing sway.",
    "wobble": "**Wobble** (about 6-10 Hz, its frequency nearly constant with speed): the front assembly shakes "
              "about the steering axis while the rest of the machine hardly moves; the steering damper, trail "
              "and the front tyre's relaxation length decide its damping. Often confused with weave: wobble is "
              "fast and in the handlebar, weave slow and in the whole machine.",
    "capsize": "**Capsize** (a real root, no oscillation): a slow fall to one side, the machine leaning and "
               "turning into the lean; at high speed mildly unstable, so slowly that the rider corrects it "
               "without noticing.",
    "castering": "**Castering** (a real root, fast and always stable): the front wheel lining up behind the "
                 "steering axis like a shopping trolley's caster.",
}

machine = v("stab_machine", "motorcycle")
bike = machine == "bicycle"
lim = LIMITS[machine]
pre = f"stab_{machine}"
VIEWS = ["Root locus and critical speeds", "Mode shapes", "Response to a push on the handlebar"]
view = v("stab_view", VIEWS[0])
# The machine and the view rerun the page (they change the controls); the setup sliders below and the
# view's own controls rerun only the view's fragment (state.rerun_only).
VIEW = "stability_view"


def _label(lab: str) -> str:
    return "Benchmark bicycle" if lab == "bicycle" else lab


def _setup_name(lab: str) -> str:
    return "benchmark-bicycle" if bike else state.get(lab).name


@st.fragment(key=VIEW)
def stability_view():
    """The chosen view of the chosen machine(s): its chart, its controls, notes and CSVs."""
    rng = v(f"{pre}_range", lim["range"][1])
    shape_kmh = v(f"{pre}_shape_speed", lim["shape"][1])
    resp_kmh = v(f"{pre}_resp_speed", lim["resp"][1])
    torque = v(f"{pre}_torque", lim["torque"][1])
    pulse = v("stab_pulse", 0.2)
    machines = {"bicycle": None} if bike else page.setups_in_view()
    # Charts first (motodyn_ui.page): containers in the order shown, the chart drawn into its slot, controls
    # last. One view at a time, as on the Cornering page: a setup slider then redraws one chart, not three.
    alerts, top, slot, below = (st.container() for _ in range(4))
    for lab in [lab for lab, s in machines.items() if s is not None]:
        try:
            cs.params(machines[lab])
        except ValidationError as exc:
            alerts.error(f"Setup {lab} cannot be used by the motorcycle model: {exc}. It is left out of this page; "
                         "fix it on the Setups A and B page.")
            del machines[lab]

    def per_machine(what: str, compute) -> dict:
        """{label: compute(setup)}; a setup the model cannot use gets its message and keeps its last result."""
        out = {}
        for lab, s in machines.items():
            with alerts:
                res = page.compute_or_last(f"stab_{what}_{machine}_{lab}", lambda s=s: compute(s),
                                           f"{what.capitalize()} of {_label(lab) if bike else 'setup ' + lab}")
            if res is not None:
                out[lab] = res
        return out

    if view == VIEWS[0]:
        lo, hi = (max(x * KMH, 0.0 if bike else 0.5) for x in rng)
        hi = max(hi, lo + 1.0)
        loci = per_machine("root locus", lambda s: cs.locus(s, lo, hi))
        records = per_machine("critical speeds", cs.summary)
        if loci:
            fig = fs.locus_figure({_label(a): m for a, m in loci.items()}, {_label(a): r for a, r in records.items()})
            page.chart(plot.named(fig, "stability-root-locus", [_setup_name(a) for a in loci], machine),
                       key="stab_locus", where=slot)
        top.slider("Speed range (km/h)", *lim["range"][0], step=1.0, key=k(f"{pre}_range", lim["range"][1]))
        with below:
            st.caption("Real part > 0: the mode grows (unstable); the green band is stable. The complex plane "
                       "shows the upper half (the lower is its mirror image); frequencies are the damped ones. "
                       "Grey dots are the other roots (the tyres' lagging side forces and the fast steer root; some "
                       "lie below the view: double-click the chart to see them all). Setup B is dashed, with open "
                       "markers.")
            st.markdown("**Critical speeds and damping in 0-300 km/h**")
            if records:
                rows = {"weave_speed_kmh": "weave becomes stable at (km/h)",
                        "capsize_speed_kmh": "capsize becomes unstable at (km/h)",
                        "wobble_speed_kmh": "wobble becomes unstable at (km/h)",
                        "weave_best_damping_ratio": "weave: best damping ratio",
                        "weave_best_damping_speed_kmh": "weave: best damping at (km/h)",
                        "weave_least_damping_ratio": "weave: least damping ratio above that speed",
                        "weave_least_damping_speed_kmh": "weave: least damping at (km/h)",
                        "wobble_least_damping_ratio": "wobble: least damping ratio",
                        "wobble_least_damping_speed_kmh": "wobble: least damping at (km/h)"}
                if bike:
                    rows = {key: text for key, text in rows.items() if not key.startswith("wobble")}
                # A Markdown table: a few dozen cells, cheaper for the browser to redraw than st.dataframe's grid
                df = page.compare_table({_label(a): {key: r[key] for key in rows} for a, r in records.items()}, rows)
                st.markdown("| | " + " | ".join(df.columns) + " |\n|:--|" + "--:|" * len(df.columns) + "\n"
                            + "".join(f"| {i} | " + " | ".join(df.loc[i]) + " |\n" for i in df.index))
                st.caption("Damping ratio: -real part / |eigenvalue| (1 for a decaying real root, 0 on the edge of "
                           "stability, negative when growing). \"not reached\": no such speed in the range. "
                           + ("The bicycle's range starts at 0 km/h." if bike else
                              "The motorcycle's range starts at 1.8 km/h: its tyre lag divides by the speed."))
            for col, (lab, modes) in zip(st.columns(max(len(loci), 1)), loci.items()):
                with col:
                    page.csv_download(f"Download root locus {_label(lab)} (CSV)", lambda m=modes: stability_columns(m),
                                      what="stability", variant=machine, setup_name=_setup_name(lab),
                                      key=f"stab_csv_locus_{lab}")
    elif view == VIEWS[1]:
        shape_ms = max(shape_kmh * KMH, 0.0 if bike else 0.5)
        shapes = per_machine("mode shapes", lambda s: cs.shapes(s, shape_ms))
        if shapes:
            fig = fs.shape_figure({_label(a): sh for a, sh in shapes.items()},
                                  {_label(a): cs.wheelbase(machines[a]) for a in shapes}, shape_kmh)
            page.chart(plot.named(fig, "stability-mode-shapes", [_setup_name(a) for a in shapes], machine),
                       key="stab_shapes", where=slot)
        top.slider("Speed for the mode shapes (km/h)", *lim["shape"][0], step=1.0,
                   key=k(f"{pre}_shape_speed", lim["shape"][1]))
        with below:
            st.caption("Arrow length: how much each part moves, relative to the largest (lateral motion of the rear "
                       "contact per wheelbase; for the motorcycle its side slip across its heading, for the bicycle "
                       "its displacement on the road); angle: phase lead over roll (weave, capsize) or steer (wobble, "
                       "castering). Hover an arrow for the numbers. Setup B is dashed.")
            for name in cs.MODES[machine]:
                st.markdown(EXPLAIN[name])
            for col, (lab, sh) in zip(st.columns(max(len(shapes), 1)), shapes.items()):
                with col:
                    page.csv_download(f"Download mode shapes {_label(lab)} (CSV)", lambda x=sh: mode_shape_columns(x),
                                      what="mode_shapes", variant=machine, setup_name=_setup_name(lab),
                                      key=f"stab_csv_shape_{lab}")
    else:
        resp_ms = resp_kmh * KMH
        responses = per_machine("response", lambda s: cs.response(s, resp_ms, torque, pulse))
        if responses:
            fig = fs.response_figure({_label(a): r for a, r in responses.items()}, pulse)
            page.chart(plot.named(fig, "stability-response", [_setup_name(a) for a in responses], machine),
                       key="stab_resp", where=slot)
        with top:
            a, b, c = st.columns(3)
            a.slider("Speed for the response (km/h)", *lim["resp"][0], step=1.0,
                     key=k(f"{pre}_resp_speed", lim["resp"][1]))
            b.slider("Torque pulse on the handlebar, N m (+ turns it right)", *lim["torque"][0], step=lim["torque"][2],
                     key=k(f"{pre}_torque", lim["torque"][1]))
            c.slider("Pulse duration (s)", 0.05, 1.0, step=0.05, key=k("stab_pulse", 0.2))
        with below:
            st.caption("A rectangular pulse of steering torque from straight running at constant speed; the linear "
                       "model's exact response over 5 s (shaded: torque on). Positive is to the right; the path runs "
                       "up the chart, its lateral scale exaggerated. Setup B is dashed.")
            for lab, res in responses.items():
                st.markdown(f"**{_label(lab)}**: " + fs.countersteering_words(res, torque, pulse))
            for col, (lab, res) in zip(st.columns(max(len(responses), 1)), responses.items()):
                with col:
                    page.csv_download(f"Download response {_label(lab)} (CSV)", lambda r=res: response_columns(r),
                                      what="response", variant=machine, setup_name=_setup_name(lab),
                                      key=f"stab_csv_resp_{lab}")


r1, r2 = st.columns([1, 2])
r1.radio("Machine", list(MACHINES), key="stab_machine", format_func=MACHINES.get)
r2.radio("Chart", VIEWS, key="stab_view")
stability_view()
if bike:
    st.info("The benchmark bicycle's 25 parameters are fixed (Meijaard et al. 2007, Table 1); the sliders "
            "below edit the motorcycle's setups.")
st.markdown(f"**What matters for stability** (sliders edit setup {which})")
if not bike:
    plot.edit_b_note(which)
s1, s2, s3, s4 = st.columns(4)
with s1:
    state.bound(st.slider, f"Caster angle, deg ({which})", "chassis.caster", key="stab_caster",
                to_ui=deg[0], to_si=deg[1], min_value=18.0, max_value=35.0, step=0.5, disabled=bike, reruns=(VIEW,))
    state.bound(st.slider, f"Trail, m ({which})", "chassis.trail", key="stab_trail",
                min_value=0.05, max_value=0.15, step=0.001, format="%.3f", disabled=bike, reruns=(VIEW,))
with s2:
    state.bound(st.slider, f"Steering damper, N m s/rad ({which})", "chassis.steering_damping",
                key="stab_damper", min_value=0.0, max_value=40.0, step=0.5, disabled=bike, reruns=(VIEW,))
    state.bound(st.slider, f"Rear CG ahead of the rear contact, m ({which})", "chassis.rear_cg_from_rear",
                key="stab_rear_cg", min_value=0.3, max_value=1.0, step=0.005, format="%.3f", disabled=bike,
                reruns=(VIEW,))
with s3:
    state.bound(st.slider, f"Front tyre relaxation length, m ({which})", "chassis.front_relaxation_length",
                key="stab_relax_f", min_value=0.05, max_value=0.6, step=0.01, disabled=bike, reruns=(VIEW,))
    state.bound(st.slider, f"Rear tyre relaxation length, m ({which})", "chassis.rear_relaxation_length",
                key="stab_relax_r", min_value=0.05, max_value=0.6, step=0.01, disabled=bike, reruns=(VIEW,))
with s4:
    state.bound(st.slider, f"Front frame mass, kg ({which})", "chassis.front_mass", key="stab_front_mass",
                min_value=10.0, max_value=60.0, step=0.5, disabled=bike, reruns=(VIEW,))
    state.bound(st.slider, f"Front frame inertia about the steering axis, kg m2 ({which})",
                "chassis.front_yaw_inertia", key="stab_front_izz", min_value=0.1, max_value=2.0, step=0.01,
                disabled=bike, reruns=(VIEW,))
