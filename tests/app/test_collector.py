"""Issue 16: a built page is frozen out of the garbage collector's scans (app.collector).

In the 20-page load test the server's full collections grew with its sessions to
1.0-1.7 s, and the slowest ``/liveness`` answers were those pauses. Pages built through
the dashboard's application (``app.main.application``, its gate's build hooks) after
:func:`app.collector.start` leave what a collection scans as it was; a closed page's
objects go at the next reclaim; the reclaim comes after ``RECLAIM_AFTER`` closed pages
or the last one closed. The pages here are a plain Panel page of 60 sliders (about
9 000 tracked objects), not the dashboard: what is measured is the build hook.
"""

import asyncio
import gc
import threading
import weakref

import pytest

pn = pytest.importorskip("panel")

from panel.io.session import generate_session  # noqa: E402

from railmodel.app import collector  # noqa: E402
from railmodel.app.main import application  # noqa: E402

SLIDERS = 60


@pytest.fixture
def pages():
    """(application of the dashboard's wrapper around a page of sliders, its pages)."""
    made = []

    def factory():
        page = pn.Column(*[pn.widgets.FloatSlider(name=f"s{i}") for i in range(SLIDERS)])
        made.append(weakref.ref(page))
        return page

    yield application(factory)["/"], made
    collector.stop()


def _scanned() -> int:
    gc.collect()
    return len(gc.get_objects())  # what a full collection walks (the frozen are not in it)


def test_a_built_page_leaves_the_collectors_scan_as_it_was(pages):
    app, made = pages
    before = _scanned()
    plain = [generate_session(app) for _ in range(2)]  # not started: Python's own way
    grown = _scanned() - before
    assert grown > 4000  # two pages' widgets and models, all scanned by every collection
    collector.start()
    before = _scanned()
    frozen = [generate_session(app) for _ in range(2)]
    # named tolerance: a tenth of what two pages add without it (the hook's freeze leaves
    # only the objects made after it in the page's build, none here)
    assert _scanned() - before < grown / 10, (grown, _scanned() - before)
    assert collector.stats()["live"] == 2 and len(plain) == len(frozen) == 2


def _close(app, session) -> None:
    """As Bokeh's server discards a session: its document's destroyed-callbacks (the
    handler Bokeh's server adds to every application), then its end."""
    from bokeh.application.handlers.document_lifecycle import DocumentLifecycleHandler

    context = session.document.session_context
    # in a thread of its own: the browser tests leave an event loop running in this one
    runner = threading.Thread(target=lambda: asyncio.run(
        DocumentLifecycleHandler().on_session_destroyed(context)))
    runner.start()
    runner.join()
    session.destroy()


def test_a_closed_pages_objects_go_at_the_reclaim(pages):
    app, made = pages
    plain = generate_session(app)  # not frozen: a control of the closing here
    _close(app, plain)
    del plain
    gc.collect()
    assert made[-1]() is None
    collector.start()
    session = generate_session(app)
    page = made[-1]
    assert page() is not None
    _close(app, session)
    del session
    gc.collect()
    assert page() is not None  # frozen: a collection does not free its cycles
    collector.reclaim()  # what the closes schedule on the loop
    assert page() is None  # given back and collected


class _Loop:
    def __init__(self):
        self.calls = []

    def call_later(self, delay, fn):
        self.calls.append((delay, fn))


def test_a_reclaim_comes_after_enough_closed_pages_or_the_last(pages, monkeypatch):
    from tornado import ioloop

    app, _ = pages
    loop = _Loop()
    monkeypatch.setattr(ioloop.IOLoop, "current", staticmethod(lambda: loop))
    collector.start()
    n = collector.RECLAIM_AFTER + 2
    sessions = [generate_session(app) for _ in range(n)]  # built: counted, closes hooked
    assert collector.stats()["live"] == n == len(sessions)
    reclaims = collector.stats()["reclaims"]
    for _ in range(collector.RECLAIM_AFTER - 1):
        collector._closed(None)
    assert loop.calls == []  # pages closed, but not enough yet
    collector._closed(None)
    assert [d for d, _ in loop.calls] == [collector.RECLAIM_DELAY_S]
    collector._closed(None)
    assert len(loop.calls) == 1  # one reclaim scheduled at a time
    loop.calls[0][1]()  # it runs: counts start again
    assert collector.stats()["closed"] == 0 and collector.stats()["reclaims"] == reclaims + 1
    live = collector.stats()["live"]
    for _ in range(live - 1):
        collector._closed(None)
    assert len(loop.calls) == 1
    collector._closed(None)  # the last open page closed
    assert len(loop.calls) == 2


def test_freezing_can_be_turned_off(pages, monkeypatch):
    from railmodel.errors import InputError

    app, _ = pages
    monkeypatch.setenv(collector.ENV_FREEZE, "0")
    collector.start()
    before = _scanned()
    generate_session(app)
    assert _scanned() - before > 2000 and not collector.stats()["on"]
    monkeypatch.setenv(collector.ENV_FREEZE, "yes")
    with pytest.raises(InputError, match=collector.ENV_FREEZE):
        collector.start()
