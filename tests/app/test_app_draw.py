"""Issue 16 (and 13's slider step): a view's in-place update is planned in the drawing
thread and only applied on the event loop (app.main.Dashboard._draw / _fast_update).

The Dashboard as a Python object with its page in a Bokeh document (no server): a pad
step's Dispersion data are planned in a thread of their own, as the server's drawing
thread does, and applied; a plan made for figures that were drawn anew meanwhile is not
applied to the old figures but planned again for the new ones."""

import threading

import numpy as np
import pytest

pytest.importorskip("panel")
from bokeh.models import ColumnDataSource  # noqa: E402

from railmodel.app import compute  # noqa: E402

VIEW = "Dispersion"


@pytest.fixture
def page(drawn):
    _, d = drawn(VIEW)  # the figures are drawn into a document
    assert d._drawn_plots(d.panes[VIEW])
    return d


def _step(d, up: bool = True):
    """A pad step's snapshot and compute results, not yet drawn (without a server the
    Dashboard would draw them at once, when its state changes)."""
    ky = d.state.config["pad.ky"]
    refresh, d._refresh = d._refresh, lambda *a, **k: None
    try:
        assert d.state.set_key("pad.ky", ky * (1.5 if up else 1 / 1.5)) is None
    finally:
        d._refresh = refresh
    snap = d._snapshot()
    return snap, compute.view_data(VIEW, snap)


def _in_thread(fn, *args):
    out = []
    th = threading.Thread(target=lambda: out.append(fn(*args)), name="railmodel-draw-test")
    th.start()
    th.join(timeout=120)
    return out[0]


def _sources(plan) -> list:
    return [(m, v) for todo in plan[1] for m, attr, v in todo
            if attr == "data" and isinstance(m, ColumnDataSource)]


def _equal(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fc" and b.dtype.kind in "fc":
        return np.array_equal(a, b, equal_nan=True)
    return np.array_equal(a, b)  # labels, hover text


def _same(src, data) -> bool:
    return set(src.data) == set(data) and all(_equal(src.data[k], data[k]) for k in data)


def test_a_step_planned_in_the_drawing_thread_is_what_the_loop_draws(page):
    snap, data = _step(page)
    obj, texts, plan = _in_thread(page._draw, VIEW, snap, data)
    assert plan is not None and plan[1] is not None  # same structure: planned there
    sources = _sources(plan)
    assert sources and not all(_same(src, new) for src, new in sources)  # new data
    assert page._fast_update(VIEW, obj, plan)
    assert all(_same(src, new) for src, new in sources)  # drawn as planned


def test_a_plan_for_figures_drawn_anew_meanwhile_is_planned_again(page):
    snap, data = _step(page)
    obj, texts, stale = _in_thread(page._draw, VIEW, snap, data)
    old = _sources(stale)
    before = [dict(src.data) for src, _ in old]
    page._sigs[VIEW] = None  # the next draw rebuilds the figures (new Bokeh models)
    snap2, data2 = _step(page, up=False)
    obj2, texts2, _ = page._draw(VIEW, snap2, data2)
    page._show(VIEW, obj2)
    assert page._drawn_plots(page.panes[VIEW]) != stale[0]  # figures drawn anew
    assert page._fast_update(VIEW, obj, stale)  # the stale plan, for the new figures
    for (src, _), was in zip(old, before):  # the old figures untouched
        assert all(_equal(src.data[k], was[k]) for k in was)
    fresh = page._fast_plan(VIEW, obj)
    assert all(_same(src, new) for src, new in _sources(fresh))  # obj's data drawn
