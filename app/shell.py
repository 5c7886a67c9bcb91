"""The page's HTML shell, sent at once to every new session while its document is built.

Bokeh answers a page request only once the session's document is built (our page:
0.8-1.4 s on this 2-core machine), and the browser starts loading its scripts (about
1 s) only then. The HTML itself holds no content of the document: the template's
sections, one element per root of the document, which the browser fills in the order
of the document's roots once it has pulled the document over the socket. Every
dashboard page has the same roots in the same order, so one shell serves them all.

:func:`install` builds that shell once per server process, from a page that is never
started (its dashboard computes nothing) and is then detached from its watchers, and
turns on Panel's ``reuse_sessions = "warm"`` with this shell as the cached session: a
page request is answered from the shell at once, and the session's own document is
built meanwhile (through the session gate and in its worker thread, with the request's
URL query, as before), while the browser loads the scripts. The shell carries no
request's data: it is made by the server, not taken from a first visitor's session.

Panel's page render also points the document's stylesheets at this server (not Panel's
CDN) and records where later models find theirs: with the shell that render is the
shell's, so :func:`prepare` does it for each session's document once it is built.

A session is built when its page is requested, before its browser connects, and
:func:`hold_until_loaded` keeps it until the page is loaded (Bokeh would discard it after
15 s without a connection, and under load browsers took longer).

The busy page (over the session cap) has the same roots as the dashboard's page
(:func:`app.layout.busy_page`), so it fits the shell too.
"""

from __future__ import annotations

import sys

__all__ = ["install", "SWITCH_INTERVAL_S", "FIRST_CONNECT_S", "installed", "prepare",
           "hold_until_loaded"]

#: the interpreter lock's switch interval of the server process (seconds; Python's
#: default is 0.005). The loop serves the page's scripts and the sessions' messages in
#: many short steps, each of which needs the lock: while a page is built or a view drawn
#: in a worker thread, each such step waited up to the 5 ms default for it.
SWITCH_INTERVAL_S = 0.0005

#: a session built for a page request is kept this long for its browser to load the page
#: (seconds). Bokeh discards a session without a connection after 15 s; the page is
#: answered at once and its session built meanwhile, one at a time, and with 20 pages
#: opening on this 2-core machine the browsers connected up to a minute after their
#: sessions were built: 8-9 of 20 sessions were discarded unused and built again when
#: their browser came (the load test's session log: 27-29 builds for 20 pages). Once the
#: page is loaded (or after this long) Bokeh's own rule applies again, so a closed page's
#: session goes after 15 s as before.
FIRST_CONNECT_S = 120.0

_PATH = "/"


def _key(request) -> str:
    """Panel's session key of a page request: one shell for every request of the page."""
    return _PATH


def installed() -> bool:
    from panel.config import config
    from panel.io.state import state

    return bool(config.reuse_sessions) and _PATH in state._sessions


def install(make_page) -> None:
    """Build the shell from ``make_page()`` (a page like every session's, not started) and
    serve every new page request from it; set the server's lock switch interval."""
    from panel.config import config
    from panel.io.application import build_applications
    from panel.io.document import _cleanup_doc
    from panel.io.session import generate_session
    from panel.io.state import state

    sys.setswitchinterval(SWITCH_INTERVAL_S)
    # a session of its own (without a request), as Panel warms applications: its
    # document gets the roots a served session's does (the browser-info root included)
    shell = generate_session(build_applications({_PATH: make_page})[_PATH])
    shell.block_expiration()  # kept for the server's life: it is never a live session
    _cleanup_doc(shell.document, destroy=False)  # no watcher of its widgets runs any more
    # Bokeh's first serialization of each model class is slow: done here, not in the
    # first visitor's page (its document took 0.94 s to send, the next pages' 0.13 s)
    shell.document.to_json()
    config.reuse_sessions = "warm"
    state._session_key_funcs[_PATH] = _key
    state._sessions[_PATH] = shell


def hold_until_loaded(doc) -> None:
    """Keep the session of ``doc`` (just built for a page request) until its browser has
    loaded the page, :data:`FIRST_CONNECT_S` at most. Called once the document is built
    (in the build thread), before Bokeh makes the session: the hold starts on the loop once
    the session exists."""
    from panel.io.state import set_curdoc, state

    def hold() -> None:
        context = doc.session_context
        session = context.session if context is not None else None
        if session is None or session.destroyed:
            return
        session.block_expiration()
        held = [True]

        def unblock() -> None:  # once: the page is loaded or the time is up
            if held:
                held.clear()
                session.unblock_expiration()

        with set_curdoc(doc):
            state.onload(unblock)
        doc.add_timeout_callback(unblock, int(1e3 * FIRST_CONNECT_S))

    if doc.session_context is not None:
        doc.add_next_tick_callback(hold)


def prepare(doc) -> None:
    """What Panel's page render does to a session's document (the page is rendered from
    the shell): its stylesheets and those of models added later load from this server
    (``static/extensions/panel/``), not from Panel's CDN (an air-gapped page lost its
    styles and icons)."""
    from panel.config import config
    from panel.io.resources import LOCAL_DIST, patch_model_css
    from panel.io.state import set_curdoc, state

    with set_curdoc(doc):
        rel = state.rel_path
    dist_url = f"{rel}/{LOCAL_DIST}" if rel else LOCAL_DIST
    doc._template_variables["theme_name"] = config.theme
    doc._template_variables["dist_url"] = dist_url
    for root in list(doc.roots):
        patch_model_css(root, dist_url=dist_url)
