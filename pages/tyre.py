"""Tyre calculator (thesis 1.1, tire.m)."""

import dataclasses

import pandas as pd
import streamlit as st

from motodyn_core import ValidationError, parse_tyre_code
from motodyn_ui import figures, page, state

page.header("Tyre calculator", "tire.m: a size code such as 180/55-17 or 180/55 ZR17 gives the tyre's dimensions.")

typed = st.text_input("Tyre size code", key=state.kept("tyre_code", state.get(state.edit_target()).tyres.rear))
code, tyre = page.compute_or_last("tyre", lambda: (typed, parse_tyre_code(typed)), "Not a tyre size") or st.stop()
valid = code == typed   # else the page shows the last valid tyre, which must not be applied as if typed

mm = tyre.as_mm()
left, right = st.columns([2, 3])
with left:
    table = pd.DataFrame({"value": [mm["width_mm"], mm["height_mm"], mm["rim_mm"], mm["diameter_mm"],
                                    mm["radius_mm"], mm["section_radius_mm"]]},
                         index=["section width W (mm)", "sidewall height (mm)", "rim diameter (mm)",
                                "overall diameter (mm)", "radius (mm)", "cross-section radius t (mm)"])
    st.table(table.style.format("{:.1f}"))
    st.metric("Rolling radius (corrected models)", f"{tyre.radius:.4f} m")
    page.csv_download("Download dimensions (CSV)", {k: [v] for k, v in {"code": code, **mm}.items()},
                      what="tyre", variant="tire-m", setup_name=code, key="tyre_csv")
    st.caption("Apply as the rear tyre: the corrected models take its radius as the rear wheel's rolling "
               "radius and t as the cross-section radius of the roll angle (the as-published models keep the "
               "thesis's 0.316 m).")
    if not valid:
        st.caption(f"The box holds no valid size code: correct it to apply a tyre (the table shows {code}).")
    for which in state.WHICH:
        if st.button(f"Apply to setup {which}", key=f"tyre_apply_{which}", disabled=not valid):
            s = state.get(which)
            try:
                new = dataclasses.replace(s, tyres=dataclasses.replace(s.tyres, rear=code))
            except ValidationError as exc:
                st.error(f"Setup {which} unchanged: {exc}")
            else:
                state.put(which, new)
                st.success(f"Setup {which}: rear tyre {code}, rolling radius {tyre.radius:.4f} m (corrected models).")
with right:
    page.chart(figures.tyre_section_figure(tyre, code), key="tyre_fig")
