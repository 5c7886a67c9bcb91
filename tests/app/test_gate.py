"""Issue 16: a burst of new sessions leaves /liveness answered (app.gate).

A real Panel server with the dashboard's application wrapper (``app.main.application``)
around a factory that holds the event loop for ``BUILD_S`` per page (as a page build
does). Eight pages requested at once: without the gate the loop ran all eight builds
before it read the next request (a health check waited about 8 x BUILD_S); with it, a
health check waits for one build at most."""

import socket
import threading
import time
import urllib.request

import pytest

pn = pytest.importorskip("panel")

from railmodel.app.main import application  # noqa: E402

#: the time one page build holds the loop here (seconds)
BUILD_S = 0.5
PAGES = 8
#: a health check may wait for the build running when it arrives, and one more (its
#: accept, read and answer are separate rounds of the loop): 3 x BUILD_S leaves room for
#: a loaded machine and is far below the 8 x BUILD_S without the gate
LIVENESS_BOUND_S = 3 * BUILD_S


def _slow_page():
    t = time.perf_counter()
    while time.perf_counter() - t < BUILD_S:  # holds the loop, as building a page does
        pass
    return pn.pane.Markdown("page")


def test_a_burst_of_new_sessions_leaves_liveness_answered():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    apps = application(_slow_page)
    srv = pn.serve(apps, port=port, address="127.0.0.1", threaded=True, show=False,
                   liveness=True, websocket_origin=[f"127.0.0.1:{port}"])
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(100):
            try:
                urllib.request.urlopen(url + "/liveness", timeout=1)
                break
            except OSError:
                time.sleep(0.1)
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
    finally:
        srv.stop()
    assert status == {i: 200 for i in range(PAGES)}  # every page served
    assert apps["/"].gate.waited >= 1  # the burst met a closed gate
    assert max(waits) < LIVENESS_BOUND_S, waits
