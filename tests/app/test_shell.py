"""Issue 13 (first plot): every page request is answered from one HTML shell (app.shell).

The browser fills the shell's root elements in the order of the session's document
roots, so the shell must have the roots of every page the server builds (the
dashboard's page and the busy page over the session cap). A page request must be
answered before its document is built (that is the point: the browser loads its
scripts meanwhile), and the shell must carry nothing of any request. The browser
journeys (``test_browser_journeys.py``: links with non-default values on every preset,
two sessions, the busy page in ``test_browser_safety.py``) run against a server with the
shell installed, as ``railmodel serve`` has it."""

import textwrap
import time
import urllib.request

import pytest

pytest.importorskip("panel")


def _roots(doc) -> list:
    return [(type(r).__name__, tuple(getattr(r, "tags", ()))) for r in doc.roots]


def _session_of(factory):
    from panel.io.application import build_applications
    from panel.io.document import _cleanup_doc
    from panel.io.session import generate_session

    session = generate_session(build_applications({"/": factory})["/"])
    roots = _roots(session.document)
    _cleanup_doc(session.document)  # the session ends (its cap place is freed)
    return roots


def test_the_shell_has_the_roots_of_the_page_and_of_the_busy_page(monkeypatch):
    from railmodel.app import main

    shell_roots = _session_of(main.page_shell)
    page_roots = _session_of(main.create_app)  # as a served session's: with a session context
    assert page_roots == shell_roots
    assert ("BrowserInfo", ()) in shell_roots  # only a document with a session has it
    monkeypatch.setattr(main.inputs, "max_sessions", lambda: 0)  # every place taken
    busy = []

    def busy_page():
        page = main.create_app()
        busy.append(page)
        return page

    assert _session_of(busy_page) == shell_roots
    assert not hasattr(busy[0], "dashboard")  # it was the busy page


SERVER = textwrap.dedent("""
    import os, sys, time
    import panel as pn
    from railmodel.app import layout, shell
    from railmodel.app.main import Dashboard, application

    flag, built = sys.argv[2], sys.argv[3]

    def page():  # waits for the test's word before it returns the page
        t = time.time()
        while not os.path.exists(flag) and time.time() - t < 60:
            time.sleep(0.05)
        p = layout.page(Dashboard())
        with open(built, "w") as f:
            f.write("built")
        return p

    def main():
        shell.install(lambda: layout.page(Dashboard()))
        pn.serve(application(page), port=int(sys.argv[1]), address="127.0.0.1",
                 show=False, liveness=True, websocket_origin=["127.0.0.1:" + sys.argv[1]])

    if __name__ == "__main__":
        main()
""")


def test_a_page_is_answered_before_its_document_is_built_and_carries_no_request(tmp_path):
    from .test_gate import script_server

    flag, built = tmp_path / "go", tmp_path / "built"
    with script_server(tmp_path, SERVER, flag, built) as url:
        marker = "rmQueryMarker7"
        html = urllib.request.urlopen(f"{url}/?preset=thesis-bibloc&pad.ky={marker}",
                                      timeout=30).read().decode()
        # answered while the session's page waits for the flag (not built yet)
        assert not built.exists()
        assert "data-root-id" in html and marker not in html and "pad.ky" not in html
        html2 = urllib.request.urlopen(url + "/", timeout=30).read().decode()
        assert html2.count("data-root-id") == html.count("data-root-id")
        flag.write_text("go")
        t1 = time.time()
        while not built.exists():  # the request's own session is built meanwhile
            assert time.time() - t1 < 60, "the session's document was never built"
            time.sleep(0.1)


@pytest.fixture
def first_page(monkeypatch):
    """``first_page(waiting) -> (figures, dashboard, pending job)``: a served session's
    document as built (Bokeh's session context, as in the server), with ``waiting`` other
    pages at the gate; the page waits as long as its first view takes (the 1 s of the
    server would make these tests depend on this machine's speed). Ended afterwards."""
    from bokeh.models import Plot
    from panel.io.application import build_applications
    from panel.io.document import _cleanup_doc
    from panel.io.session import generate_session

    from railmodel.app import gate, main

    monkeypatch.setattr(main, "FIRST_VIEW_WAIT_S", 120.0)
    sessions = []

    def make(waiting: int):
        monkeypatch.setattr(gate, "pages_waiting", lambda: waiting)
        made = []

        def factory():
            page = main.create_app()
            made.append(page.dashboard)
            return page

        session = generate_session(build_applications({"/": factory})["/"])
        sessions.append(session)
        plots = [m for m in session.document.models if isinstance(m, Plot)]
        return plots, made[0], made[0]._pending

    yield make
    for session in sessions:
        _cleanup_doc(session.document)


def test_a_page_is_built_with_its_first_view_drawn_in(first_page):
    """The first view is drawn into the page while it is built (off the loop): its
    figures are in the document the browser pulls, nothing left for the loop to draw."""
    plots, dash, pending = first_page(waiting=0)
    assert plots and pending is None
    assert "Dispersion updated" in dash.status.object
    assert dash.active_view not in dash._stale


def test_with_pages_waiting_the_first_view_is_drawn_when_it_arrives(first_page):
    """Other pages wait for the gate: this one does not wait for its first view (the
    counterpart: the figures are not in the document yet, the view is pending)."""
    plots, dash, pending = first_page(waiting=1)
    assert not plots and pending is not None


def test_a_built_page_loads_its_styles_from_this_server_also_for_later_models():
    """Panel's page render points a document's stylesheets at the server; with the shell
    that render is the shell's, so each session's document gets it once built
    (``shell.prepare``): no stylesheet of the page, nor of a tab's content added later,
    is asked of Panel's CDN (an air-gapped server's page lost its styles)."""
    from bokeh.document import Document
    from bokeh.models import ImportedStyleSheet
    from panel.io.resources import CDN_DIST, LOCAL_DIST

    from railmodel.app.main import VIEW_NAMES, application

    made = []

    def factory():
        from railmodel.app import layout
        from railmodel.app.main import Dashboard

        made.append(Dashboard())
        return layout.page(made[-1])

    app = application(factory)["/"]
    doc = Document()
    app.gate.build(doc)
    assert doc._template_variables["dist_url"] == LOCAL_DIST

    def cdn() -> list:
        return [m.url for m in doc.models if isinstance(m, ImportedStyleSheet)
                and m.url.startswith(CDN_DIST)]

    assert [m for m in doc.models if isinstance(m, ImportedStyleSheet)] and cdn() == []
    made[0].tabs.active = VIEW_NAMES.index("Decay")  # its content joins the page now
    assert cdn() == []


def test_a_step_after_the_first_view_drawn_into_the_page_goes_in_place(first_page):
    """The page's template aliases a pane drawn with the page under its fake root: the
    first view drawn into the page is still one drawn plot, so a slider step's update is
    planned in place (it counted twice, and every step was redrawn through HoloViews on
    the loop: 0.45-0.53 s a step in the server)."""
    from railmodel.app import compute

    plots, dash, pending = first_page(waiting=0)
    assert plots and pending is None
    name = dash.active_view
    assert len(dash._drawn_plots(dash.panes[name])) == 1
    refresh, dash._refresh = dash._refresh, lambda *a, **k: None
    try:
        dash.state.set_key("pad.ky", dash.state.config["pad.ky"] * 1.3)
    finally:
        dash._refresh = refresh
    snap = dash._snapshot()
    obj, texts, plan = dash._draw(name, snap, compute.view_data(name, snap))
    assert isinstance(plan, tuple) and plan[1] is not None


def test_a_new_structure_drawn_before_its_pane_was_in_the_page_is_rendered_off_the_loop(
        first_page):
    """The drawing thread drew a view while its pane was not in the page yet (the page
    still being built, pages waiting at the gate): on the loop it is not rendered there
    but handed back to the drawing thread and put in the page when rendered; until then
    the page keeps what it showed and the status is not 'updated'."""
    import threading

    import panel as pn

    from railmodel.app import compute

    plots, dash, pending = first_page(waiting=1)
    assert not plots and pending is not None
    pending["fut"].exception(timeout=120)  # its draw came back (to the loop, not run here)
    doc, name = dash._doc, dash.active_view
    queued = []
    doc.add_next_tick_callback = lambda cb: queued.append(cb)
    snap = dash._snapshot()
    obj, texts = dash._view(name, snap, compute.view_data(name, snap))
    renders = []
    real = pn.pane.HoloViews._render

    def counted(self, *a):
        renders.append(threading.current_thread().name)
        return real(self, *a)

    pn.pane.HoloViews._render = counted
    try:
        dash._finish(name, obj, texts, 0.0, None)  # as the loop does with no rendered plot
        assert dash.panes[name].object is None and "updated" not in dash.status.object
        def adopt():  # the drawing thread's hand-back (gate.DRAWS.run of _adopt)
            return [cb for cb in queued if getattr(cb, "args", (None,))[0] == dash._adopt]

        t = time.time()
        while not adopt():  # rendered in the drawing thread, then handed to the loop
            assert time.time() - t < 120, "never handed back"
            time.sleep(0.05)
        assert renders and threading.current_thread().name not in renders
        loop_renders = len(renders)
        before = len(queued)

        def loop_turns():  # the adoption, then what Panel deferred to the next ticks
            import asyncio
            import inspect

            asyncio.run(adopt()[0]())
            for cb in queued[before:]:
                out = cb()
                if inspect.isawaitable(out):
                    asyncio.run(out)

        th = threading.Thread(target=loop_turns)
        th.start()
        th.join(timeout=120)
    finally:
        pn.pane.HoloViews._render = real
    assert len(renders) == loop_renders  # nothing rendered when put in the page
    assert len(dash._drawn_plots(dash.panes[name])) == 1
    assert f"{name} updated" in dash.status.object
