"""motodyn dashboard: entry point, routing and the widgets shared by every page."""

import streamlit as st

import motodyn_ui
from motodyn_ui import state

new_session = state.init()
if new_session:
    # Once per session: the browser keeps the page config across reruns, and each resend costs it a
    # title, favicon and layout update on every slider move.
    st.set_page_config(page_title="motodyn", page_icon=":material/two_wheeler:", layout="wide")

pages = [
    st.Page("pages/home.py", title="Home", icon=":material/home:", default=True),
    st.Page("pages/tyre.py", title="Tyre calculator", icon=":material/tire_repair:"),
    st.Page("pages/acceleration.py", title="Acceleration", icon=":material/speed:"),
    st.Page("pages/gearing.py", title="Gearing", icon=":material/settings:"),
    st.Page("pages/cornering.py", title="Cornering", icon=":material/turn_right:"),
    st.Page("pages/stability.py", title="Stability", icon=":material/balance:"),
    st.Page("pages/braking.py", title="Braking", icon=":material/do_not_step:"),
    st.Page("pages/laptime.py", title="Lap time", icon=":material/timer:"),
    st.Page("pages/setups.py", title="Setups A and B", icon=":material/tune:"),
    st.Page("pages/errata.py", title="Thesis errata", icon=":material/fact_check:"),
]
page = st.navigation(pages)

with st.sidebar:
    st.radio("Sliders edit setup", state.WHICH, key=state.kept("edit_target", "A"), horizontal=True)
    st.checkbox("Overlay setup B on A", key=state.kept("compare", False))
    st.caption(f"**A**: {state.get('A').name}  \n**B**: {state.get('B').name}")
    if new_session:
        # Last in the sidebar: dropped on the next run, it shifts no other element (Streamlit matches
        # elements by position, and a shifted chart would be drawn anew).
        state.replace_history()

page.run()
state.sync_query_params()
motodyn_ui.freeze_startup_objects()   # after the first run, once its page's imports are done
