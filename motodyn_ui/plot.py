"""Plotly charts that update in place: a Streamlit v2 component around ``Plotly.react``.

``st.plotly_chart`` derives its element's identity from the figure, so every new
figure unmounts the chart and Plotly draws it from scratch (``purge`` and
``newPlot``, about ten thousand DOM changes for Figure 20). This component keeps
its identity under a fixed key and hands each new figure to ``Plotly.react`` on
the same div, which updates the chart's existing DOM instead of rebuilding it;
an unchanged figure is not redrawn at all. It lives in the page's own DOM (no
iframe), so the chart is the same ``.js-plotly-plot`` div as before.

The Plotly bundle is the one the ``plotly`` package ships (``package_data/plotly.min.js``), so the
browser draws with the same Plotly.js the figures were validated against, offline. Streamlit has no
public way to serve a Python package's file to a v2 component (v2 serves only the assets of an
installed component package); its public components.v1 ``declare_component(path=...)`` registers
a folder with the component file server, and that server answers ``component/<name>/<file>``.
That URL shape is Streamlit's, not a documented API: it is built here only (:data:`BUNDLE_URL`),
and tests/test_browser.py fetches it from a live server and checks the Plotly.js version, so a
Streamlit or Plotly upgrade that moves it fails that test by name instead of leaving blank charts.

A figure may carry layout variants for narrow charts in ``layout.meta.narrow`` (a list of
``{"below": px, "layout": patch}``, see :mod:`motodyn_ui.figures`): the browser applies, widest
first, the patch of every ``below`` that the chart's width is under, and redraws when a resize
crosses one. Subplots are laid out in fractions of the chart, so this is the only way six panels
stay readable on a phone.

The modebar has no "Share chart" (it uploads the figure to Plotly's cloud), and its PNG export
is named after the page, setup and model (:func:`named`).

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
_BUNDLE = components_v1.declare_component("plotly_bundle", path=_BUNDLE_DIR)
#: Where the browser fetches Plotly.js: the only place that knows Streamlit's URL for it (see above).
BUNDLE_URL = f"component/{_BUNDLE.name}/plotly.min.js"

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

// The layout for the chart's width: the base, patched by every variant it is narrower than, widest first.
function layoutFor(layout, width) {
  const variants = ((layout.meta || {}).narrow || []).filter((v) => width < v.below)
    .sort((a, b) => b.below - a.below);
  let out = layout;
  for (const v of variants) {
    out = Object.assign({}, out);
    for (const [k, p] of Object.entries(v.layout)) {
      const base = out[k];
      out[k] = base && p && typeof base === "object" && typeof p === "object" && !Array.isArray(p)
        ? Object.assign({}, base, p) : p;
    }
  }
  return [out, variants.length ? variants[variants.length - 1].below : 0];
}

function draw(div, Plotly) {
  const fig = div.__motodynFig;
  const [layout, variant] = layoutFor(fig.layout, div.parentElement.clientWidth || window.innerWidth);
  div.__motodynVariant = variant;
  div.style.minHeight = (layout.height || 450) + "px";
  return Plotly.react(div, fig.data, layout, fig.config).then(() => {
    div.dataset.renders = String(Number(div.dataset.renders) + 1);
    div.dataset.renderedAt = String(performance.now());
  });
}

export default function ({ data, parentElement }) {
  let div = parentElement.querySelector(":scope > .motodyn-chart");
  if (!div) {
    div = document.createElement("div");
    div.className = "motodyn-chart";
    div.dataset.renders = "0";
    parentElement.appendChild(div);
    // A resize that crosses a variant's width redraws with that variant; others only resize.
    new ResizeObserver(() => {
      if (div.__motodynVariant === undefined || !window.Plotly || !div.isConnected) return;   // not drawn yet
      const [, variant] = layoutFor(div.__motodynFig.layout, parentElement.clientWidth);
      if (variant !== div.__motodynVariant) draw(div, window.Plotly);
    }).observe(parentElement);
  }
  div.__motodynFig = typeof data === "string" ? JSON.parse(data) : data;
  // A newer figure may arrive while this one waits for the bundle: draw only the newest.
  const seq = (div.__motodynSeq = (div.__motodynSeq || 0) + 1);
  loadPlotly()
    .then((Plotly) => seq === div.__motodynSeq && draw(div, Plotly))
    .catch((err) => { div.textContent = "The chart could not be drawn: " + err.message; });
  // Streamlit calls this before every new figure as well as on unmount: free the chart
  // (its resize listener holds the div) only once the div has left the page.
  return () => setTimeout(() => { if (!div.isConnected && window.Plotly) window.Plotly.purge(div); }, 0);
}
""" % BUNDLE_URL

_component = st.components.v2.component("motodyn.plotly", js=_JS, isolate_styles=False)

# "Share chart" (sendChartToCloud) would upload the figure to plotly.com: removed, and no server to send to.
_CONFIG = {"responsive": True, "displaylogo": False, "showSendToCloud": False, "plotlyServerURL": "",
           "modeBarButtonsToRemove": ["sendChartToCloud"]}


def edit_b_note(which: str) -> None:
    """At a page's controls: say so when they edit setup B but the charts show A alone.

    The overlay switch lives in the sidebar, far from these sliders; without the note a moved
    slider changes nothing on screen.
    """
    if which == "B" and not st.session_state.get("compare", False):
        st.warning("These sliders edit setup B, but the charts show setup A only: turn on **Overlay setup B "
                   "on A** in the sidebar to see B.", icon=":material/visibility_off:")


def named(fig: dict, what: str, setups: list[str], variant: str) -> dict:
    """``fig`` with its PNG export named ``motodyn_<what>_<variant>_<setup>[_vs_<setup B>]``."""
    from .page import slug

    name = "_vs_".join(slug(s) for s in setups)
    fig["layout"].setdefault("meta", {})["filename"] = f"motodyn_{what}_{variant}_{name}"
    return fig


def config(fig: dict) -> dict:
    """The Plotly config a figure is drawn with: the modebar without sharing, its PNG named (:func:`named`)."""
    filename = fig["layout"].get("meta", {}).get("filename", "motodyn_chart")
    return {**_CONFIG, "toImageButtonOptions": {"format": "png", "filename": filename}}


def spec(fig: dict) -> str:
    """The JSON the browser receives for a figure dict (see :mod:`motodyn_ui.figures`): data, layout, config."""
    return plotly.io.json.to_json_plotly({"data": fig["data"], "layout": fig["layout"], "config": config(fig)})


def chart(fig: dict, *, key: str) -> None:
    """Draw a Plotly figure dict under a fixed key, redrawn in place when the figure changes."""
    _component(key=key, data=spec(fig), width="stretch")
