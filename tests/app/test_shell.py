"""Issue 13 (first plot): every page request is answered from one HTML shell (app.shell).

The browser fills the shell's root elements in the order of the session's document
roots, so the shell must have the roots of every page the server builds (the
dashboard's page and the busy page over the session cap). A page request must be
answered before its document is built (that is the point: the browser loads its
scripts meanwhile), and the shell must carry nothing of any request. The browser
journeys (``test_browser_journeys.py``: links with non-default values on every preset,
two sessions, the busy page in ``test_browser_safety.py``) run against a server with the
shell installed, as ``railmodel serve`` has it."""

import os
import signal
import socket
import subprocess
import sys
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
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    script = tmp_path / "server.py"
    script.write_text(SERVER)
    flag, built = tmp_path / "go", tmp_path / "built"
    proc = subprocess.Popen([sys.executable, str(script), str(port), str(flag), str(built)],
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
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=30)
