"""Browser-test fixtures: one in-process dashboard server, Debian chromium for Playwright."""

import os
import shutil
import socket
import time
import urllib.request

import pytest

ARTIFACTS = os.path.join(os.path.dirname(__file__), "..", "..", "test-artifacts")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def find_chromium() -> str | None:
    """``$RAILMODEL_CHROMIUM``, else ``chromium`` (Debian) or ``chromium-browser`` on PATH."""
    env = os.environ.get("RAILMODEL_CHROMIUM")
    if env:
        return env if os.access(env, os.X_OK) else None
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="session")
def chromium():
    path = find_chromium()
    if path is None:
        pytest.skip("browser tests need chromium: install Debian's 'chromium' (and "
                    "'chromium-driver' for PNG/SVG export) or set RAILMODEL_CHROMIUM")
    return path


@pytest.fixture(scope="session")
def browser_type_launch_args(browser_type_launch_args, chromium):
    return {**browser_type_launch_args, "executable_path": chromium, "args": FLAGS}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def server():
    """(base URL, list of the Dashboards of the sessions opened so far)."""
    pn = pytest.importorskip("panel")
    from railmodel.app import shell
    from railmodel.app.main import application, build_spare, create_app, page_shell, warm_up

    sessions = []

    def factory():
        page = create_app()
        if hasattr(page, "dashboard"):  # not the "server busy" page
            sessions.append(page.dashboard)
        return page

    warm_up()
    shell.install(page_shell)  # as app.main.serve: pages answered from one HTML shell
    build_spare()  # and the first page's dashboard built ahead, the next ones when idle
    port = _free_port()
    srv = pn.serve(application(factory, ahead=True), port=port, address="127.0.0.1", threaded=True,
                   show=False,
                   liveness=True, websocket_origin=[f"127.0.0.1:{port}"])
    url = f"http://127.0.0.1:{port}"
    for _ in range(100):
        try:
            urllib.request.urlopen(url + "/liveness", timeout=1)
            break
        except OSError:
            time.sleep(0.1)
    yield url, sessions
    srv.stop()
    from railmodel.app import jobs

    jobs.shutdown()  # the compute processes warm_up started


@pytest.fixture(scope="session")
def artifacts():
    os.makedirs(ARTIFACTS, exist_ok=True)
    return ARTIFACTS


@pytest.fixture
def dash():
    """A started dashboard (no browser): the app as a Python object, first view drawn."""
    from railmodel.app.main import Dashboard

    d = Dashboard()
    d.start()
    return d


@pytest.fixture
def drawn():
    """``drawn(view) -> (document, Dashboard)``: a dashboard whose page is in a Bokeh
    document (the figures exist, as in a session), ``view`` shown and its first view
    drawn; the current document is reset afterwards."""
    pn = pytest.importorskip("panel")
    from bokeh.document import Document

    from railmodel.app.main import VIEW_NAMES, Dashboard

    def make(view: str = "Dispersion"):
        doc = Document()
        pn.state.curdoc = doc
        d = Dashboard()
        doc.add_root(d.__panel__().get_root(doc))
        d.tabs.active = VIEW_NAMES.index(view)
        d.start()
        return doc, d

    yield make
    pn.state.curdoc = None
