"""motodyn_ui: the dashboard's side of motodyn (state, cached calls, figures, export).

Only this package and the pages import streamlit and plotly; the physics is in
:mod:`motodyn_core`.
"""
