"""motodyn_ui: the dashboard's side of motodyn (state, cached calls, figures, export).

Only this package and the pages import streamlit and plotly; the physics is in
:mod:`motodyn_core`.
"""

import gc


def freeze_startup_objects() -> None:
    """Take the objects alive now out of Python's cyclic collector, once per process.

    Streamlit, Plotly, pandas and NumPy leave over a hundred thousand long-lived objects,
    and every rerun allocates enough for a full collection to walk all of them again:
    measured here, a 100-200 ms pause of the server on most slider moves. Frozen objects
    are still freed by reference counting; only cycles among them are kept, so the
    collection before freezing frees the cycles that are garbage already.
    """
    if gc.get_freeze_count():
        return
    gc.collect()
    gc.freeze()
