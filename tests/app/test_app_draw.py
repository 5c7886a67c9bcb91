"""Issue 16 (and 13's slider step): a view's in-place update is planned in the drawing
thread and only applied on the event loop (app.main.Dashboard._draw / _fast_update);
a view of a new structure is rendered to its figures in that thread too (the loop only
puts them in the page); a key slider's step reaches the session without Panel's 50 ms
batching wait, and the drawn views are applied one at a time with the loop's other work
in between (no timer).

The Dashboard as a Python object with its page in a Bokeh document (no server): a pad
step's Dispersion data are planned in a thread of their own, as the server's drawing
thread does, and applied; a plan made for figures that were drawn anew meanwhile is not
applied to the old figures but planned again for the new ones."""

import asyncio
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


def test_a_key_slider_step_reaches_the_session_without_panels_50_ms_wait():
    """Panel holds a change from the browser for ``_debounce`` (50 ms) unless it is a
    priority change: a key slider's ``value`` and ``value_throttled`` are (the step
    starts on the loop's next round); another slider waits, as before."""
    import panel as pn
    from bokeh.document import Document

    from railmodel.app.main import Dashboard, KeySlider

    class Ctx:  # what Panel asks of a session's context here
        id = "test"
        request = None

    d = Dashboard()
    doc = Document()
    ctx = Ctx()
    doc._session_context = lambda: ctx
    timers, ticks = [], []
    doc.add_timeout_callback = lambda cb, ms: timers.append(ms)
    doc.add_next_tick_callback = lambda cb: ticks.append(cb)
    key = d.controls["pad.ky"].slider
    assert isinstance(key, KeySlider)
    for attr in ("value", "value_throttled"):
        model = key.get_root(doc)
        key._server_change(doc, model.ref["id"], None, attr, key.value, key.value + 0.01)
        key._events.clear()
    assert timers == [] and len(ticks) == 2
    plain = pn.widgets.FloatSlider(start=0, end=1)
    model = plain.get_root(doc)
    plain._server_change(doc, model.ref["id"], None, "value_throttled", 0, 0.5)
    assert timers == [plain._debounce] and len(ticks) == 2  # the counterpart: held


def test_drawn_views_applied_one_at_a_time_with_the_loops_other_work_between():
    """``gate.DRAWS`` (gap 0: no timer per step): two draws ready together run one after
    the other, and work the loop had ready, or the first draw scheduled, runs between."""
    from railmodel.app import gate

    assert gate.DRAWS.gap_s == 0.0
    order = []

    async def main():
        g = gate.LoopGate(gap_s=gate.DRAWS.gap_s)
        loop = asyncio.get_running_loop()

        def first():
            order.append("draw 1")
            loop.call_soon(order.append, "between")

        runs = [asyncio.ensure_future(g.run(first)),
                asyncio.ensure_future(g.run(order.append, "draw 2"))]
        loop.call_soon(order.append, "ready before")
        await asyncio.gather(*runs)

    # in a thread of its own: the browser tests' Playwright keeps a loop in this one
    th = threading.Thread(target=asyncio.run, args=(main(),))
    th.start()
    th.join(timeout=60)
    assert order == ["ready before", "draw 1", "between", "draw 2"]


def _curve_data(model) -> list:
    """The (x, y) of every line of a Bokeh layout, sorted (Bokeh's ``select`` walks the
    models in no fixed order)."""
    from bokeh.models import GlyphRenderer, Line

    out = []
    for r in model.select({"type": GlyphRenderer}):
        if isinstance(r.glyph, Line):
            d = r.data_source.data
            out.append((np.asarray(d[r.glyph.x]), np.asarray(d[r.glyph.y])))
    return sorted(out, key=lambda xy: tuple(np.nan_to_num(xy[1][:: max(1, len(xy[1]) // 8)])))


def test_a_view_of_a_new_structure_is_rendered_in_the_drawing_thread(drawn):
    """Another quantity (receptance: another axis) is a new structure: its figures are
    rendered in the drawing thread for the page's pane; on the loop the pane takes them
    as they are (no render there), they are the page's figures, drawn as a render of the
    same view on the loop draws it, and the next step goes into them in place."""
    import holoviews as hv

    from railmodel.app import main

    doc, d = drawn("Mobility")
    name = "Mobility"
    refresh, d._refresh = d._refresh, lambda *a, **k: None
    try:
        assert d.state.set_mobility("receptance") is None
    finally:
        d._refresh = refresh
    snap = d._snapshot()
    obj, texts, plan = _in_thread(d._draw, name, snap, compute.view_data(name, snap))
    assert isinstance(plan, main._Rendered) and plan.obj is obj
    renders = []
    real = main.pn.pane.HoloViews._render
    main.pn.pane.HoloViews._render = lambda self, *a: renders.append(1) or real(self, *a)
    try:
        d._finish(name, obj, texts, 0.0, plan)
    finally:
        main.pn.pane.HoloViews._render = real
    assert renders == []  # nothing rendered on the loop
    assert d._drawn_plots(d.panes[name]) == (plan.plot,)
    assert doc.get_model_by_id(plan.plot.state.id) is plan.plot.state  # the page's figures
    drawn_lines = _curve_data(plan.plot.state)
    fresh = _curve_data(hv.render(obj, backend="bokeh"))
    assert drawn_lines and len(drawn_lines) == len(fresh)
    assert all(_equal(a[0], b[0]) and _equal(a[1], b[1]) for a, b in zip(drawn_lines, fresh))
    # a step of the same structure: planned and drawn in place into these figures
    ky = d.state.config["pad.ky"]
    d._refresh = lambda *a, **k: None
    try:
        d.state.set_key("pad.ky", ky * 1.5)
    finally:
        d._refresh = refresh
    snap = d._snapshot()
    obj2, texts2, plan2 = _in_thread(d._draw, name, snap, compute.view_data(name, snap))
    assert not isinstance(plan2, main._Rendered) and plan2[1] is not None
    d._finish(name, obj2, texts2, 0.0, plan2)
    assert d._drawn_plots(d.panes[name]) == (plan.plot,)
    stepped = _curve_data(plan.plot.state)
    assert len(stepped) == len(drawn_lines) and not all(
        _equal(a[1], b[1]) for a, b in zip(stepped, drawn_lines))  # new data, same figures
