"""New sessions' pages and drawn views one at a time, so a burst of them leaves the event loop free in between.

Bokeh builds a session's document (our ``create_app`` and its Bokeh models) in one
piece on the server's event loop, and a view's Bokeh figures are built there too.
When 20 browsers opened the page at once, 20 such pieces were ready together and a
``/liveness`` request (or another session's slider step) waited behind all of them
(issue 16: up to 9.6 s; the loop runs every callback that is ready before it looks
at its sockets again). :class:`SessionGate` is a Bokeh application handler: its
``on_session_created`` awaits a lock before Bokeh builds the document (waiting
sessions are not ready work of the loop) and then a short timer (``GAP_S``: the loop
runs all its other pending work meanwhile, a health check's several read and write
steps included); its ``modify_document``, which Bokeh calls after ``create_app``,
releases it. :data:`DRAWS` does the same for the views drawn when results come back
from the compute processes (with one round of the loop between them instead of the
timer: they are drawn in the drawing thread and only put in the page on the loop). So
at most one such piece runs between two rounds of everything else, and a health check
waits for one piece at most. A page build that
never reaches the release (an exception in another hook) frees the gate after
``HOLD_MAX_S``.

The build itself runs in a worker thread inside the gate (:func:`build_off_the_loop`,
what Bokeh 3.10 and newer do themselves): the loop answers health checks and the other
sessions while a page is built (the build shares the interpreter lock with it, which
Python hands over every few ms). The gate's release, called in that thread, is handed
to the loop: an ``asyncio.Lock`` is not thread-safe, and released from another thread
its next waiter would sleep until the loop next woke. The document a browser pulls once
its page is loaded is serialized in a worker thread too (:func:`pull_off_the_loop`, what
Bokeh 3.10 does itself).
"""

from __future__ import annotations

import asyncio
import logging
import threading
import weakref

from bokeh.application.handlers.handler import Handler

log = logging.getLogger(__name__)

__all__ = ["SessionGate", "LoopGate", "DRAWS", "HOLD_MAX_S", "GAP_S", "build_off_the_loop",
           "pull_off_the_loop", "pages_waiting"]

#: the gate is released after this long whatever happens (seconds)
HOLD_MAX_S = 30.0
#: before each page build the loop is left to its other work for this long (seconds)
GAP_S = 0.02
#: the gate's idle work (``SessionGate.idle``) starts this long after a page's build
#: (seconds): the page's browser pulls its document meanwhile, without competing with it
IDLE_DELAY_S = 1.0


_GATES: "weakref.WeakSet" = weakref.WeakSet()


def pages_waiting() -> int:
    """Sessions of this process waiting for a gate to build their page (a page being
    built does not wait long for its first view then: the others wait for it)."""
    return sum(g.queued for g in list(_GATES))


class SessionGate(Handler):
    """Lets one session's document be built at a time (add it after the app's handler)."""

    def __init__(self) -> None:
        super().__init__()
        self._lock: asyncio.Lock | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._holder = None
        self.waited = 0  # sessions that found the gate closed (for tests and logs)
        self.queued = 0  # sessions waiting for the gate now
        _GATES.add(self)
        #: builds a session's document in a worker thread (``build_off_the_loop``), or None
        self.build = None
        #: called with each document once built (``build_off_the_loop``)
        self.after_build: list = []
        #: called (no arguments) in a worker thread inside the gate when no page is being
        #: built, ``IDLE_DELAY_S`` after each page's build (the next page's work ahead)
        self.idle: list = []
        self._idle_due = False

    def _the_lock(self) -> asyncio.Lock:
        if self._lock is None:  # created on the server's loop, at the first session
            self._lock = asyncio.Lock()
        return self._lock

    async def on_session_created(self, session_context) -> None:
        lock = self._the_lock()
        if lock.locked():
            self.waited += 1
        self.queued += 1
        try:
            await lock.acquire()
        finally:
            self.queued -= 1
        self._loop = asyncio.get_running_loop()
        token = object()
        self._holder = token
        asyncio.get_running_loop().call_later(HOLD_MAX_S, self._release, token)
        # a timer, not ready work: the loop runs everything else that is pending (other
        # requests' reads and answers, the sessions' messages) before this page is built
        await asyncio.sleep(GAP_S)
        if self.build is not None and session_context is not None:
            doc = session_context._document
            await asyncio.to_thread(self.build, doc)
            _claim(doc)  # the session's later work runs on the loop thread

    def _release(self, token=None) -> None:
        loop = self._loop
        if loop is not None and not _running_on(loop):  # Bokeh's build thread
            loop.call_soon_threadsafe(self._release, token)
            return
        if self._lock is not None and self._lock.locked() and (
                token is None or token is self._holder):
            self._holder = None
            self._lock.release()

    def modify_document(self, doc) -> None:
        """Called by Bokeh right after the app built the document (on the loop, or in
        Bokeh's build thread): the next may start."""
        self._release(self._holder)
        loop = self._loop
        if self.idle and loop is not None:
            loop.call_soon_threadsafe(self._schedule_idle)

    def _schedule_idle(self) -> None:
        if not self._idle_due:  # one run for a burst of builds
            self._idle_due = True
            self._loop.call_later(IDLE_DELAY_S,
                                  lambda: asyncio.ensure_future(self._run_idle()))

    async def _run_idle(self) -> None:
        await self._the_lock().acquire()  # pages requested meanwhile wait for it
        token = object()
        self._holder = token
        try:
            self._idle_due = False
            for work in list(self.idle):
                try:
                    await asyncio.to_thread(work)
                except Exception:  # the pages are built without it
                    log.exception("idle work of the session gate failed")
        finally:
            self._release(token)  # (unless released already)


def build_off_the_loop(app, session_gate: SessionGate) -> None:
    """Have ``app`` (a Panel application with ``session_gate`` among its handlers) build
    each session's document in a worker thread inside the gate, as Bokeh 3.10 and newer do
    themselves: the loop answers health checks and other sessions during a build (they
    share the interpreter lock with it, which Python hands over every few ms), and one
    document is built at a time. Bokeh's own call of ``initialize_document`` afterwards
    finds the document built and returns; if the build in the thread failed, that call
    builds it on the loop as before."""
    built: "weakref.WeakSet" = weakref.WeakSet()
    base = type(app)

    class OffTheLoop(base):
        def initialize_document(self, doc):
            if doc in built:
                built.discard(doc)
                return
            base.initialize_document(self, doc)
            _after(doc)

    def _after(doc) -> None:
        for hook in session_gate.after_build:
            hook(doc)

    def build(doc) -> None:
        try:
            base.initialize_document(app, doc)
        except BaseException:
            doc.clear()  # built again on the loop from an empty document
            raise
        _after(doc)
        built.add(doc)

    app.__class__ = OffTheLoop
    session_gate.build = build


def _bokeh_serializes_off_the_loop() -> bool:
    import bokeh

    try:
        return tuple(int(p) for p in bokeh.__version__.split(".")[:2]) >= (3, 10)
    except ValueError:  # a development version: as the newest
        return True


def pull_off_the_loop() -> bool:
    """Have Bokeh serialize a session's document for its browser (the reply to its
    ``PULL-DOC``) in a worker thread, under the session's document lock, as Bokeh 3.10
    and newer do themselves; True if this Bokeh needed it (then installed, once, for the
    process). Bokeh 3.9 (Python 3.11, the Docker image) made the reply on the loop: the
    whole page's models walked: 0.15 s for an idle server here, 2.1-2.7 s in a loop log of
    the 20-page load test (``/liveness`` waiting behind it)."""
    from bokeh.server import session as bokeh_session

    if _bokeh_serializes_off_the_loop():
        return False
    cls = bokeh_session.ServerSession
    if getattr(cls, "_railmodel_pull_off_the_loop", False):
        return True

    def reply(protocol, request_id, document):
        message = protocol.create("PULL-DOC-REPLY", request_id, document)
        for part in ("header_json", "metadata_json", "content_json"):
            getattr(message, part)  # encoded here, the loop only writes them
        return message

    def _handle_pull(self, message, connection):
        return asyncio.to_thread(reply, connection.protocol, message.header["msgid"],
                                 self.document)

    cls._handle_pull = bokeh_session._needs_document_lock(_handle_pull)
    cls._railmodel_pull_off_the_loop = True
    return True


def _claim(doc) -> None:
    """Panel records the thread that built a document and treats changes from any other
    thread as threaded (held and dispatched later): after a build in a worker thread the
    document belongs to the loop's thread again."""
    from panel.io.state import state

    owners = getattr(state, "_thread_id_", None)
    if owners is not None and doc in owners:
        owners[doc] = threading.get_ident()


def _running_on(loop) -> bool:
    try:
        return asyncio.get_running_loop() is loop
    except RuntimeError:  # no loop runs in this thread
        return False


class LoopGate:
    """Heavy pieces of event-loop work (a view drawn into a session's page) one at a time
    across sessions, each after a ``gap_s`` timer (0: one round of the loop): when many
    sessions' results arrive together they are drawn one by one with the loop's other
    work in between, not all in one round of the loop."""

    def __init__(self, gap_s: float = GAP_S) -> None:
        self._locks: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
        self.gap_s = gap_s

    async def run(self, fn, *args):
        loop = asyncio.get_running_loop()
        lock = self._locks.get(loop)
        if lock is None:
            lock = self._locks[loop] = asyncio.Lock()
        async with lock:
            await asyncio.sleep(self.gap_s)
            return fn(*args)


#: the dashboard's view drawing (app.main.Dashboard._done): drawn in the drawing thread,
#: only applied on the loop (a few ms; a round of the loop's other work in between, its
#: sockets polled: no timer, which cost every slider step its 20 ms)
DRAWS = LoopGate(gap_s=0.0)
