"""Plotly charts that update in place: a Streamlit v2 component around ``Plotly.react``.

``st.plotly_chart`` derives its element's identity from the figure, so every new
figure unmounts the chart and Plotly draws it from scratch (``purge`` and
``newPlot``, about ten thousand DOM changes for Figure 20). This component keeps
its identity under a fixed key and hands each new figure to ``Plotly.react`` on
the same div, which updates the chart's existing DOM instead of rebuilding it;
an unchanged figure is not redrawn at all. It lives in the page's own DOM (no
iframe), so the chart is the same ``.js-plotly-plot`` div as before.

The Plotly bundle is the one the ``plotly`` package ships; Streamlit serves it
through a components.v1 declaration of that package folder. The page loads it
once, on the first chart.

Each redraw stamps its chart div with ``data-renders`` (a counter) and
``data-rendered-at`` (``performance.now()``): tests and the latency benchmark
wait on them instead of guessing.
"""

from __future__ import annotations

import os

import plotly
import streamlit as st
import streamlit.components.v1 as components_v1

_BUNDLE_DIR = os.path.join(os.path.dirname(plotly.__file__), "package_data")
# Registers the folder with Streamlit's component file server; never mounted as a component.
components_v1.declare_component("plotly_bundle", path=_BUNDLE_DIR)
BUNDLE_URL = f"component/{__name__}.plotly_bundle/plotly.min.js"

_JS = """
const BUNDLE = %r;

function loadPlotly() {
  if (!window.__motodynPlotly) {
    window.__motodynPlotly = new Promise((resolve, reject) => {
      if (window.Plotly) { resolve(window.Plotly); return; }
      const s = document.createElement("script");
      s.src = new URL(BUNDLE, document.baseURI).href;
      s.onload = () => resolve(window.Plotly);
      s.onerror = () => { window.__motodynPlotly = null; reject(new Error("Plotly did not load from " + s.src)); };
      document.head.appendChild(s);
    });
  }
  return window.__motodynPlotly;
}

export default function ({ data, parentElement }) {
  let div = parentElement.querySelector(":scope > .motodyn-chart");
  if (!div) {
    div = document.createElement("div");
    div.className = "motodyn-chart";
    div.dataset.renders = "0";
    parentElement.appendChild(div);
  }
  const fig = typeof data === "string" ? JSON.parse(data) : data;
  div.style.minHeight = (fig.layout.height || 450) + "px";
  // A newer figure may arrive while this one waits for the bundle: draw only the newest.
  const seq = (div.__motodynSeq = (div.__motodynSeq || 0) + 1);
  loadPlotly()
    .then((Plotly) => seq === div.__motodynSeq && Plotly.react(div, fig.data, fig.layout, fig.config)
      .then(() => {
        div.dataset.renders = String(Number(div.dataset.renders) + 1);
        div.dataset.renderedAt = String(performance.now());
      }))
    .catch((err) => { div.textContent = "The chart could not be drawn: " + err.message; });
  // Streamlit calls this before every new figure as well as on unmount: free the chart
  // (its resize listener holds the div) only once the div has left the page.
  return () => setTimeout(() => { if (!div.isConnected && window.Plotly) window.Plotly.purge(div); }, 0);
}
""" % BUNDLE_URL

_component = st.components.v2.component("motodyn.plotly", js=_JS, isolate_styles=False)

_CONFIG = {"responsive": True, "displaylogo": False}


def spec(fig: dict) -> str:
    """The JSON the browser receives for a figure dict (see :mod:`motodyn_ui.figures`): data, layout, config."""
    return plotly.io.json.to_json_plotly({"data": fig["data"], "layout": fig["layout"], "config": _CONFIG})


def chart(fig: dict, *, key: str) -> None:
    """Draw a Plotly figure dict under a fixed key, redrawn in place when the figure changes."""
    _component(key=key, data=spec(fig), width="stretch")
