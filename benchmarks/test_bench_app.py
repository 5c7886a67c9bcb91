"""Server-side cost of one dashboard update (reported, not asserted).

A pad-stiffness change on the single-layer thesis-soft track: recompute the
stages (caches cleared) and build the Dispersion and Mobility view objects.
The browser round trip is measured by ``benchmarks/bench_app_browser.py``.
"""

import pytest

pytest.importorskip("panel")

from railmodel.app import compute  # noqa: E402
from railmodel.app.main import Dashboard  # noqa: E402


@pytest.mark.parametrize("view", ["Dispersion", "Mobility", "Decay", "Wave shapes"])
def test_bench_app_update_after_pad_change(benchmark, view):
    dash = Dashboard()
    values = iter([100e6 + k * 1e6 for k in range(100000)])

    def step():
        compute.clear()
        dash.state.set_key("pad.ky", next(values))
        return dash.view_object(view)

    benchmark(step)


@pytest.mark.parametrize("preset", ["thesis-soft", "fishbourne-renewed"])
@pytest.mark.parametrize("view", ["Dispersion", "Mobility", "Decay", "Wave shapes"])
def test_bench_app_periodic_update_after_pad_change(benchmark, view, preset):
    """The same step on periodic supports (issue 9): Bloch waves, band analysis (Dispersion),
    three load positions (Mobility), virtual EN 15461 and ISO 3095 margins (Decay)."""
    from railmodel.app import compute_extra

    dash = Dashboard()
    dash.state.load_preset(preset)
    dash.state.set_key("support.layout", "periodic")
    values = iter([100e6 + k * 1e6 for k in range(100000)])

    def step():
        compute.clear()
        compute_extra.clear()
        dash.state.set_key("pad.ky", next(values))
        return dash.view_object(view)

    benchmark(step)


def test_bench_app_session_page(benchmark):
    """A new session's page as the server's event loop builds it (issue 16): the Dashboard,
    the template and their Bokeh models in a fresh document (``create_app`` minus the
    first view's compute, which runs in a compute process)."""
    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from railmodel.app import layout

    def page():
        doc = Document()
        with set_curdoc(doc):
            layout.page(Dashboard()).server_doc(doc)
        return len(doc.models)

    n = benchmark(page)
    print(f"\n{n} Bokeh models on the first page")
