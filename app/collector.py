"""The server process's cyclic garbage collector: built pages frozen out of its scans, closed pages' garbage collected in batches.

Python's collector pauses every thread of the process while it scans, and its full
(oldest-generation) collections scan every object the process tracks. A dashboard
session holds about 70 000 of them (Panel widgets and their watchers, Bokeh models and
their property containers, HoloViews plots) beside the server's 340 000 of its own: in
the issue 16 load test (20 pages opening on this 2-core machine) the server's full
collections grew with its sessions from 0.27 to 1.67 s (ten of them over 0.25 s in three
minutes), and four of the five slowest ``/liveness`` answers (0.76-1.66 s) were such a
pause, to the few milliseconds.

So every object alive when the server has warmed up, and again when a page has been
built, is frozen (:func:`gc.freeze`: moved out of the collector's generations; reference
counting still frees what it can). A collection then scans only what came after the last
page's build: a page's own short-lived work, not the other sessions. What only the
collector can free of a frozen object, a cycle of a closed page, waits for a **reclaim**:
everything is put back, collected once, what lives is frozen again. That is one full
collection, as Python's own, but only when :data:`RECLAIM_AFTER` pages have closed since
the last, when the last open page has closed, or at a page's build or close once
:data:`RECLAIM_EVERY_S` have passed since the last (the objects a live page drops after a
freeze, a redrawn view's old figures, wait for it too; only a freeze adds to what waits).
The memory so held is bounded by that: a closed page's share is about 10 MB.

``RAILMODEL_GC_FREEZE=0`` leaves the collector as Python has it.
"""

from __future__ import annotations

import gc
import os
import threading
import time

from railmodel.errors import InputError

__all__ = ["ENV_FREEZE", "RECLAIM_AFTER", "RECLAIM_EVERY_S", "RECLAIM_DELAY_S", "enabled",
           "start", "stop", "freeze", "page_built", "reclaim", "stats"]

ENV_FREEZE = "RAILMODEL_GC_FREEZE"
#: a reclaim after this many closed pages (their frozen cycles: about 10 MB each)
RECLAIM_AFTER = 8
#: and at a page's build or close once this long has passed since the last (seconds)
RECLAIM_EVERY_S = 600.0
#: a reclaim waits this long after the page close that asks for it (Bokeh and Panel
#: finish destroying the page's document meanwhile; closes in a burst make one reclaim)
RECLAIM_DELAY_S = 3.0

_LOCK = threading.Lock()
_STATE = {"on": False, "live": 0, "closed": 0, "last": time.monotonic(),
          "scheduled": False, "reclaims": 0, "freezes": 0}


def enabled() -> bool:
    """Freezing on (``RAILMODEL_GC_FREEZE``: 1, the default, or 0)."""
    raw = os.environ.get(ENV_FREEZE, "").strip()
    if raw in ("", "1"):
        return True
    if raw == "0":
        return False
    raise InputError(ENV_FREEZE, raw, "0 or 1")


def start() -> None:
    """The server process has warmed up (:func:`app.main.serve`): freeze what it holds,
    and from now on each page once built (unless ``RAILMODEL_GC_FREEZE=0``)."""
    if not enabled():
        return
    with _LOCK:
        _STATE.update(on=True, live=0, closed=0, last=time.monotonic(), scheduled=False)
    freeze()


def stop() -> None:
    """Back to Python's own collection: nothing frozen, pages no longer counted."""
    with _LOCK:
        _STATE["on"] = False
    gc.unfreeze()


def freeze() -> None:
    """Collect what is garbage now (a scan of what is not frozen yet), freeze the rest."""
    if not _STATE["on"]:
        return
    gc.collect()
    gc.freeze()
    with _LOCK:
        _STATE["freezes"] += 1


def reclaim() -> None:
    """Unfreeze, collect everything once (closed pages' cycles), freeze what lives."""
    if not _STATE["on"]:
        return
    with _LOCK:
        _STATE.update(closed=0, last=time.monotonic(), scheduled=False)
        _STATE["reclaims"] += 1
    gc.unfreeze()
    freeze()


def stats() -> dict:
    """Freezing on, pages open and closed since the last reclaim, reclaims and freezes so
    far."""
    with _LOCK:
        return {k: _STATE[k] for k in ("on", "live", "closed", "reclaims", "freezes")}


def page_built(doc) -> None:
    """A page's document is built (the gate's ``after_build`` hook, in the build thread):
    freeze it, and count its session's close."""
    if not _STATE["on"]:
        return
    freeze()
    if doc.session_context is None:
        return
    with _LOCK:
        _STATE["live"] += 1
    doc.on_session_destroyed(_closed)
    doc.add_next_tick_callback(_check)  # on the loop: the time rule


def _closed(_session_context) -> None:
    """On the loop: a page's session is destroyed."""
    with _LOCK:
        _STATE["live"] = max(0, _STATE["live"] - 1)
        _STATE["closed"] += 1
    _check()


def _check() -> None:
    """On the loop: a reclaim, :data:`RECLAIM_DELAY_S` from now, if one is due. Only a
    freeze (a page built) can add to what waits for it, so this runs after each."""
    with _LOCK:
        due = (_STATE["closed"] >= RECLAIM_AFTER
               or (_STATE["closed"] and _STATE["live"] == 0)
               or time.monotonic() - _STATE["last"] >= RECLAIM_EVERY_S)
        if not due or _STATE["scheduled"]:
            return
        _STATE["scheduled"] = True
    from tornado.ioloop import IOLoop

    IOLoop.current().call_later(RECLAIM_DELAY_S, reclaim)
