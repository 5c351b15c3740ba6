"""Thesis errata: as published next to corrected, with why (MODEL.md)."""

import math

import numpy as np
import pandas as pd
import streamlit as st

from motodyn_core import mass_properties
from motodyn_core.rectilinear import wheelie_threshold
from motodyn_core.tables import turning_columns
from motodyn_ui import cached, figures, page, plot, state

page.header("Thesis errata", "For the active setup A: what steadyturning.m and rectilinear_motion.mdl print, "
                             "what the consistent model gives, and why.")
s = state.get("A")
# Chart first (see motodyn_ui.page): the slider and the table are drawn into these after it.
control, table = st.container(), st.container()
roll = state.value("err_roll", 30.0)
steers = tuple(np.radians(np.linspace(0.5, 12.5, 97)))
pub = cached.turning(s, "published", (math.radians(roll),), steers)
cor = cached.turning(s, "corrected", (math.radians(roll),), steers)
i = int(np.argmin(np.abs(np.degrees(steers) - 5.0)))


def at(res, attr, scale=1.0):
    v = float(np.asarray(getattr(res, attr))[0, i]) * scale
    return f"{v:.2f}" if math.isfinite(v) else "no steady turn"

deg = 180 / math.pi
rows = [
    ("1. Tyre law", "Table 9's stiffnesses are force per radian (Sharp 1971), but the listing's sideslip "
     "(1-K_phi) phi / K_lambda treats them as load-normalised: both sideslips come out near -2.5 deg "
     "whatever the steer.", "front sideslip (deg)", at(pub, "front_sideslip", deg), at(cor, "front_sideslip", deg)),
    ("2. Sign of F_sf", "The printed front lateral force points out of the turn and violates the yaw "
     "equation; this alone turns a few N m of handlebar torque into 100 N m.", "front lateral force (N)",
     at(pub, "front_lateral"), at(cor, "front_lateral")),
    ("3. Product of inertia", "I_xz = M X_G Z_G + I_xr cos(phi) uses the roll inertia 31.2 where the product "
     "1.74 belongs.", "front load (N)", at(pub, "front_load"), at(cor, "front_load")),
    ("4. Radius", "lambda_f is added into A and subtracted again in R_cr: counted twice; the exact kinematic "
     "steering angle replaces its small-angle form.", "turn radius (m)", at(pub, "radius"), at(cor, "radius")),
    ("5. Trail", "d = 0 contradicts the 0.116 m trail of Table 9: they imply a 0.0351 m fork offset.",
     "normal trail (m)", at(pub, "normal_trail"), at(cor, "normal_trail")),
    ("6. Speed and roll", "V = sqrt(g tan(phi) R) ignores the wheels' gyroscopic moments and uses the rear "
     "contact's radius instead of the centre of gravity's; the corrected balance has both wheels' gyroscopic "
     "moments (the front axle's with the exact factor cos(beta) cos(Delta)) and the steered front contact.",
     "speed (km/h)", at(pub, "speed", 3.6), at(cor, "speed", 3.6)),
    ("7. Handlebar torque", "M = -(F_sf cos B - N_f sin B) a_n is only the tyre forces' moment; the rider's "
     "torque also balances the front wheel's gyroscopic moment and the front assembly's weight and "
     "centrifugal force. Its unit is N m.", "handlebar torque (N m)", at(pub, "torque"), at(cor, "torque")),
    ("8. Vehicle balance", "The listing balances the 217.5 kg rear assembly alone; the corrected model balances "
     "the whole machine (rear frame with rider and front assembly, 248.2 kg for the preset).",
     "rear load (N)", at(pub, "rear_load"), at(cor, "rear_load")),
]
fig = figures.errata_torque_figure(np.degrees(steers), np.asarray(pub.torque)[0], np.asarray(cor.torque)[0], roll)
page.chart(plot.named(fig, "errata-handlebar-torque", [s.name], "published-and-corrected"), key="err_fig")
control.slider("Roll angle (deg)", 10.0, 50.0, step=1.0, key="err_roll")
table.table(pd.DataFrame(rows, columns=["erratum", "why", "at 5 deg of steer", "as published", "corrected"])
            .set_index("erratum"))


def both_sweeps() -> dict:
    """The published rows, then the corrected ones (the ``variant`` column tells them apart)."""
    a, b = turning_columns(pub), turning_columns(cor)
    return {k: np.concatenate([a[k], b[k]]) for k in a}


page.csv_download("Download both sweeps (CSV)", both_sweeps, what="errata", variant="published-and-corrected",
                  setup_name=s.name, key="err_csv")

st.subheader("Rectilinear model")
st.markdown(
    f"- Table 2 prints the gear factor as (39/15)_Gear: a typo for the selected gear's ratio.\n"
    f"- Table 1 stops at 11000 rpm; the thesis's curves only come out if its last piece continues above it "
    f"(second gear settles near 14300 rpm). The corrected model has a rev limiter.\n"
    f"- Table 3 splits the rolling resistance as 0.01 N_r + 0.01 N_f while the motion equation uses 0.02 m g; "
    f"the published wheelie threshold (Table 4, Table 5's machine) is "
    f"{wheelie_threshold(s, consistent_loads=False, variant='published'):.0f} N, the corrected one "
    f"{wheelie_threshold(s):.0f} N (f_w in the moment balance, the consistent machine below).\n"
    f"- F = P/V is singular at the start: fixed-step integration at 0.01 s shifts the results by seconds and "
    f"hides the wheelie. motodyn integrates adaptively and tests that tighter tolerances change nothing.")

st.subheader("One machine")
mp = mass_properties(s)
q = s.published
st.markdown(
    "The thesis describes its motorcycle twice, and the two descriptions disagree: chapter 1 (Table 5) is one "
    "260 kg body with its centre of gravity 0.461 m high on a 0.316 m rolling radius; chapter 2 (Table 9, "
    "Sharp's 1971 standard machine) is a 217.5 kg rear frame with rider and a 30.7 kg front assembly, the rear "
    "frame's centre 0.616 m high, on 0.305 m wheels; the 180/55 ZR17 tyre code gives a third radius, "
    "0.3149 m. The as-published models keep each chapter's numbers, so the thesis's figures reproduce; every "
    "corrected model uses one consistent machine, derived from the bodies and the tyre codes.")
page.table(pd.DataFrame({
    "as published: chapter 1 (Table 5)": [f"{q.mass:.1f} kg", f"{q.cg_height:.3f} m", f"{q.cg_from_rear:.3f} m",
                                          f"{q.rear_rolling_radius:.4f} m", "not used"],
    "as published: chapter 2 (Table 9)": [f"{s.chassis.rear_mass:.1f} kg (rear assembly only)",
                                          f"{s.chassis.rear_cg_height:.3f} m (rear assembly)",
                                          f"{s.chassis.rear_cg_from_rear:.3f} m (rear assembly)", "not used",
                                          f"{q.front_wheel_radius:.4f} m"],
    "corrected: the consistent machine": [f"{mp.mass:.1f} kg", f"{mp.cg_height:.3f} m", f"{mp.cg_from_rear:.3f} m",
                                          f"{mp.rear_wheel_radius:.4f} m ({s.tyres.rear})",
                                          f"{mp.front_wheel_radius:.4f} m ({s.tyres.front})"],
}, index=["mass with rider", "centre of gravity height", "centre of gravity ahead of the rear contact",
          "rear wheel radius", "front wheel radius"]))
st.caption("Setup A's values. The consistent machine's centre of gravity is the mass-weighted mean of the rear "
           "frame's and the front assembly's (docs/MODEL.md 7).")
