"""The baseline of the latency benchmark: one slider and one line of text."""

import streamlit as st

x = st.slider("Baseline slider", 0, 100, 50, key="baseline")
st.write(f"The slider is at {x}.")
