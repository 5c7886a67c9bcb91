"""Issue 16: a burst of new sessions leaves /liveness answered (app.gate).

A real Panel server, in a process of its own as ``railmodel serve`` runs (in this test
process the other tests' server thread and its sessions' clean-up share the interpreter
lock), with the dashboard's application wrapper (``app.main.application``) around a
factory that holds the event loop for ``BUILD_S`` per page (as a page build does). Eight
pages requested at once: without the gate the loop ran all eight builds before it read
the next request (a health check waited about 8 x BUILD_S: 7.5 s measured with 0.8 s
builds); with it, a health check waits for one build at most. Bokeh 3.10 and newer build
documents in a worker thread (the loop is free during a build even without the gate):
the server says where its pages were built, and the check without the gate asserts the
stall only where builds hold the loop. And one session's browser events change nothing
in another session's page."""

import asyncio
import contextlib
import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
import time
import urllib.request

import pytest

pytest.importorskip("panel")
import bokeh  # noqa: E402

#: the time one page build holds the loop here (seconds)
BUILD_S = 0.5
PAGES = 8
#: a health check may wait for the build running when it arrives, and one more (its
#: accept, read and answer are separate rounds of the loop): 3 x BUILD_S leaves room for
#: a loaded machine and is far below the 8 x BUILD_S without the gate
LIVENESS_BOUND_S = 3 * BUILD_S

SERVER = textwrap.dedent("""
    import sys, threading, time
    import panel as pn
    from railmodel.app.main import application

    def slow_page():
        where = "loop" if threading.current_thread() is threading.main_thread() else "worker"
        with open(sys.argv[3], "a") as f:  # where Bokeh builds the page
            f.write(where + "\\n")
        t = time.perf_counter()
        while time.perf_counter() - t < {build}:  # holds the loop, as a page build does
            pass
        return pn.pane.Markdown("page")

    apps = application(slow_page) if sys.argv[2] == "gate" else {{"/": slow_page}}
    pn.serve(apps, port=int(sys.argv[1]), address="127.0.0.1", show=False, liveness=True,
             websocket_origin=["127.0.0.1:" + sys.argv[1]])
""")


@contextlib.contextmanager
def script_server(tmp_path, source: str, *args):
    """A server script in a process of its own (``source`` run as ``python script PORT
    *args``), up: yields its base URL once ``/liveness`` answers; ended afterwards."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    script = tmp_path / "server.py"
    script.write_text(source)
    proc = subprocess.Popen([sys.executable, str(script), str(port), *map(str, args)],
                            start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        t0 = time.time()
        while True:
            try:
                urllib.request.urlopen(url + "/liveness", timeout=1)
                break
            except OSError:
                if time.time() - t0 > 120 or proc.poll() is not None:
                    raise AssertionError("the test server did not start")
                time.sleep(0.1)
        yield url
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)


def _burst(tmp_path, mode: str) -> tuple[dict, list, set]:
    built = tmp_path / "built.txt"
    with script_server(tmp_path, SERVER.format(build=BUILD_S), mode, built) as url:
        status = {}

        def get(i):
            status[i] = urllib.request.urlopen(url + "/", timeout=120).status

        pages = [threading.Thread(target=get, args=(i,)) for i in range(PAGES)]
        for th in pages:
            th.start()
        time.sleep(0.1)  # the burst is in
        waits = []
        t_end = time.perf_counter() + (PAGES + 2) * BUILD_S
        while time.perf_counter() < t_end:
            t = time.perf_counter()
            urllib.request.urlopen(url + "/liveness", timeout=60).read()
            waits.append(time.perf_counter() - t)
            time.sleep(0.05)
        for th in pages:
            th.join(timeout=120)
        return status, waits, set(built.read_text().split())


def test_a_burst_of_new_sessions_leaves_liveness_answered(tmp_path):
    status, waits, built = _burst(tmp_path, "gate")
    assert status == {i: 200 for i in range(PAGES)}  # every page served
    assert built == {"worker"}  # app.gate.build_off_the_loop, whatever the Bokeh
    print(f"worst health check {max(waits):.3f} s")
    assert max(waits) < LIVENESS_BOUND_S, waits


def test_without_the_gate_the_health_check_waits_for_the_whole_burst(tmp_path):
    """The same burst without the gate: the check above can fail (its bound is below
    what the loop does without the gate) where Bokeh builds pages on the loop."""
    status, waits, built = _burst(tmp_path, "none")
    assert status == {i: 200 for i in range(PAGES)}
    if built == {"worker"}:
        pytest.skip(f"this Bokeh ({bokeh.__version__}) builds pages in a worker thread: "
                    f"without the gate the loop is free during builds (worst health check "
                    f"{max(waits):.2f} s); the gate's release from that thread is tested apart")
    assert built == {"loop"}, built
    assert max(waits) > LIVENESS_BOUND_S, waits


def test_a_release_from_the_build_thread_lets_the_next_page_start_at_once():
    """Bokeh 3.10+ calls the gate's release (``modify_document``) in its build thread: the
    next waiting page must start within a few ms, not when the loop next wakes (an
    asyncio.Lock released from another thread wakes nobody: here that would be the
    ``HOLD_MAX_S`` timer, 30 s later)."""
    from railmodel.app.gate import HOLD_MAX_S, SessionGate

    gate = SessionGate()

    async def journey():
        await gate.on_session_created(None)  # the first page holds the gate
        second = asyncio.create_task(gate.on_session_created(None))
        await asyncio.sleep(0.05)
        assert not second.done()  # it waits for the first page's build
        # the first build ends in Bokeh's thread while the loop sleeps in its selector
        # (nothing else is due before the HOLD_MAX_S timer)
        build = threading.Timer(0.2, gate.modify_document, args=(None,))
        t0 = time.perf_counter()
        build.start()
        try:
            await asyncio.wait_for(second, timeout=HOLD_MAX_S / 3)
        finally:
            build.join()
        return time.perf_counter() - t0 - 0.2

    out = []  # in a thread of its own: the browser tests leave a loop running in this one
    runner = threading.Thread(target=lambda: out.append(asyncio.run(journey())))
    runner.start()
    runner.join(timeout=HOLD_MAX_S + 10)
    started, = out
    # the second page's own GAP_S timer included; 1 s leaves room for a loaded machine
    assert started < 1.0, started


def test_a_page_built_in_the_thread_is_not_built_again_by_bokeh():
    """``build_off_the_loop``: Bokeh's own ``initialize_document`` after the gate's build
    in a worker thread leaves the document as built (one call of the factory, same
    roots); a document the gate did not build is built by that call as before."""
    import panel as pn
    from bokeh.document import Document

    from railmodel.app.main import application

    calls = []

    def page():
        calls.append(threading.current_thread().name)
        return pn.pane.Markdown("page")

    app = application(page)["/"]
    doc = Document()
    builder = threading.Thread(target=app.gate.build, args=(doc,), name="page-builder")
    builder.start()
    builder.join(timeout=60)
    roots = list(doc.roots)
    assert calls == ["page-builder"] and roots
    app.initialize_document(doc)  # Bokeh's call, on the loop (3.9) or its thread (3.10)
    assert calls == ["page-builder"] and list(doc.roots) == roots
    other = Document()
    app.initialize_document(other)  # not through the gate: built here
    assert calls == ["page-builder", threading.current_thread().name] and other.roots


def test_one_sessions_browser_event_changes_nothing_in_another_sessions_page():
    """Panel's busy state is one for the whole server process: with the template's busy
    spinner, every browser event of any session set the spinner of every other session's
    page (on and off), so 20 pages made 20 times the work and each page spun with the
    others' work. A tab change arriving from one session's browser leaves the other
    session's document untouched."""
    from bokeh.document import Document
    from panel.io.state import set_curdoc

    from railmodel.app import layout
    from railmodel.app.main import Dashboard

    dashes, docs = [], []
    for _ in range(2):
        dash, doc = Dashboard(), Document()
        with set_curdoc(doc):
            layout.page(dash).server_doc(doc)
        dashes.append(dash)
        docs.append(doc)
    changes = []
    docs[1].on_change(changes.append)
    help_tab = len(dashes[0].tabs) - 1
    assert dashes[0].tabs._names[help_tab] == "Help"  # nothing to compute there
    with set_curdoc(docs[0]):
        dashes[0].tabs._process_events({"active": help_tab})  # as the browser sends it
    assert dashes[0].tabs.active == help_tab
    assert changes == []
