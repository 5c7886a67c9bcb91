"""Browser tests (Playwright on Debian chromium) against one in-process dashboard server.

Plot data are read in the page through ``Bokeh.documents`` (cut-on markers are
Bokeh ``Span`` models); the server-side session objects give the expected
numbers. Screenshots of every view go to ``test-artifacts/``.
"""

import json
import os
import shutil
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

pytest.importorskip("playwright")

from railmodel.app import compute  # noqa: E402
from railmodel.app.main import VIEW_NAMES  # noqa: E402
from railmodel import cli  # noqa: E402

#: issue 4 acceptance: the app's CSV equals the CLI's numbers to relative 1e-9
CSV_RTOL = 1e-9
#: the plotted cut-on marker is the computed eigenfrequency (double precision)
SPAN_RTOL = 1e-9
TIMEOUT_S = 20.0

SPANS_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.type === "Span") out.push(m.location);
  return out.sort((a, b) => a - b); }"""


def open_app(page, url, query=""):
    page.set_viewport_size({"width": 1400, "height": 1100})
    page.goto(url + "/" + query)
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0 && "
                           "[...Bokeh.documents[0].all_models].some("
                           "m => m.type === 'Span')", timeout=30000)


def open_ready(page, url, query="", timeout_s=120.0):
    """Open the dashboard and wait for its first view (any track type, with or without
    cut-on markers)."""
    page.set_viewport_size({"width": 1600, "height": 1000})
    page.goto(url + "/" + query, timeout=120000)  # a loaded machine takes its time
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0", timeout=60000)
    wait_for(lambda: "updated in" in status(page) or "⚠" in status(page), timeout=timeout_s)


def wait_for(fn, timeout=TIMEOUT_S, what=""):
    t0 = time.time()
    while time.time() - t0 < timeout:
        v = fn()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"condition not met in time {what}")


def status(page) -> str:
    loc = page.locator(".rm-status p")
    return loc.first.inner_text() if loc.count() else ""


def spans(page):
    return page.evaluate(SPANS_JS)


def tab(page, name):
    page.locator(".bk-tab", has_text=name).first.click()


def vertical_cuton(dash):
    c = compute.cuton(dash.state.key)
    return float(c["frequency_hz"][list(c["wave"]).index("i")])


def test_page_load_shows_all_five_views(server, page, artifacts):
    url, sessions = server
    t0 = time.time()
    open_app(page, url)
    wait_for(lambda: "updated in" in status(page), timeout=120)
    # a loaded machine can keep the page busy laying out the first plots for a while
    page.screenshot(path=os.path.join(artifacts, "view_dispersion.png"), timeout=120000)
    for name in VIEW_NAMES[1:]:
        tab(page, name)
        dash = sessions[-1]
        wait_for(lambda: dash.active_view == name and name not in dash._stale)
        time.sleep(0.8)
        page.screenshot(path=os.path.join(artifacts,
                                          f"view_{name.lower().replace(' ', '_')}.png"),
                        timeout=120000)
    assert status(page).startswith("60E1 rail")
    if not compute.noise_available():
        assert "not available in this build" in page.locator(".rm-noise-info p").first.inner_text()
    # the time is reported, not asserted (speed is measured in benchmarks/, not here)
    print(f"five views in {time.time() - t0:.1f} s")


def test_pad_slider_moves_the_plotted_vertical_cuton(server, page):
    url, sessions = server
    open_app(page, url)
    dash = sessions[-1]
    before = spans(page)
    assert any(abs(x - vertical_cuton(dash)) < SPAN_RTOL * x for x in before)
    base = page.locator(".rm-key-pad-ky .noUi-base")
    base.scroll_into_view_if_needed()  # the template's sidebar scrolls on its own
    box = base.bounding_box()
    page.mouse.click(box["x"] + 0.85 * box["width"], box["y"] + box["height"] / 2)
    wait_for(lambda: dash.state.config["pad.ky"] > 200e6)
    expected = vertical_cuton(dash)
    after = wait_for(lambda: (s := spans(page)) != before and s)
    assert any(abs(x - expected) < SPAN_RTOL * x for x in after)
    assert expected > max(x for x in before if x < 1000)  # a stiffer pad: higher cut-on


def test_switch_rail_profile_and_support_type(server, page):
    url, sessions = server
    open_app(page, url)
    dash = sessions[-1]
    page.locator(".rm-key-rail-profile select").select_option("60R1")
    wait_for(lambda: "60R1" in status(page))
    assert dash.state.config["rail.profile"] == "60R1"
    page.locator(".rm-key-support-type select").select_option("free")
    wait_for(lambda: "support free" in status(page))
    assert not page.locator(".rm-key-pad-ky .noUi-base").is_visible()


def _csv(text):
    """A CSV's table (the app's two metadata comment lines skipped)."""
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
    return np.genfromtxt(lines, delimiter=",", names=True, dtype=None,
                         encoding="utf-8")


def test_csv_download_equals_cli(server, page):
    url, sessions = server
    open_app(page, url, "?preset=thesis-soft&pad.ky=250000000.0&n=120")
    dash = sessions[-1]
    wait_for(lambda: dash.state.config["pad.ky"] == 250e6)
    page.locator(".rm-table-select select").select_option("mobility_lateral_point.csv")
    with page.expect_download() as d:
        page.locator(".rm-dl-csv button").click()
    app = _csv(open(d.value.path(), encoding="utf-8").read())
    ref = _csv(cli.run(["mobility", "--force", "z@pos2", "--set", "pad.ky=250e6", "--n",
                        "120", "--per-wave"]))
    assert app.dtype.names == ref.dtype.names and len(app) == 120
    for col in app.dtype.names:
        np.testing.assert_allclose(app[col], ref[col], rtol=CSV_RTOL)


def test_png_and_svg_exports_open(server, page, artifacts):
    from PIL import Image

    url, _ = server
    open_app(page, url)
    with page.expect_download(timeout=60000) as d:
        page.locator(".rm-dl-png button").click()
    img = Image.open(d.value.path())
    assert img.format == "PNG" and img.size[0] > 300 and img.size[1] > 300
    shutil.copy(d.value.path(), os.path.join(artifacts, "export_dispersion.png"))
    with page.expect_download(timeout=60000) as d:
        page.locator(".rm-dl-svg button").click()
    root = ET.parse(d.value.path()).getroot()
    assert root.tag.endswith("svg") and len(list(root.iter())) > 50


def test_configuration_save_reload_and_url_round_trip(server, page, tmp_path):
    url, sessions = server
    open_app(page, url)
    dash = sessions[-1]
    page.locator(".rm-typed input").fill("pad.kz=77e6")
    page.locator(".rm-typed input").press("Enter")
    wait_for(lambda: dash.state.config["pad.kz"] == 77e6)
    saved_cfg = dict(dash.state.config)
    with page.expect_download() as d:
        page.locator(".rm-save button").click()
    saved = tmp_path / "cfg.json"
    shutil.copy(d.value.path(), saved)
    assert json.loads(saved.read_text())["config"]["pad.kz"] == 77e6
    wait_for(lambda: "pad.kz=77" in page.url)
    link = page.url
    page.locator(".rm-key-rail-profile select").select_option("56E1")
    wait_for(lambda: dash.state.config["rail.profile"] == "56E1")
    page.locator(".rm-load input[type=file]").set_input_files(str(saved))
    wait_for(lambda: dash.state.config == saved_cfg)
    wait_for(lambda: "60E1" in status(page))
    page2 = page.context.new_page()
    open_app(page2, link.split("/?")[0], "?" + link.split("?", 1)[1])
    dash2 = sessions[-1]
    assert dash2 is not dash and dash2.state.config == saved_cfg
    expected = vertical_cuton(dash2)
    assert any(abs(x - expected) < SPAN_RTOL * x for x in spans(page2))
    assert set(spans(page2)) <= set(spans(page))


def test_bad_upload_shows_message_and_app_keeps_working(server, page, tmp_path):
    url, sessions = server
    open_app(page, url)
    dash = sessions[-1]
    tab(page, "Decay")
    wait_for(lambda: "Decay updated" in status(page))
    bad = tmp_path / "bad.csv"
    bad.write_text("this,is\nnot,a decay file\n")
    page.locator(".rm-upload input[type=file]").set_input_files(str(bad))
    msg = page.locator(".rm-error p", has_text="measured decay CSV")
    msg.wait_for(state="visible", timeout=10000)
    big = tmp_path / "big.csv"
    big.write_text("frequency_hz,decay_db_per_m\n" + "100,1\n" * 1_000_000)
    page.locator(".rm-upload input[type=file]").set_input_files(str(big))
    page.locator(".rm-error p", has_text="at most 5 MB").wait_for(state="visible", timeout=20000)
    good = tmp_path / "good.csv"
    good.write_text("frequency_hz,decay_db_per_m\n250,4.0\n500,2.5\n")
    page.locator(".rm-upload input[type=file]").set_input_files(str(good))
    wait_for(lambda: dash.measured is not None and "vertical" in dash.measured)
    before = dash.state.config["pad.ky"]
    page.locator(".rm-key-pad-ky .noUi-base").scroll_into_view_if_needed()  # the sidebar scrolls on its own
    box = page.locator(".rm-key-pad-ky .noUi-base").bounding_box()
    page.mouse.click(box["x"] + 0.2 * box["width"], box["y"] + box["height"] / 2)
    wait_for(lambda: dash.state.config["pad.ky"] != before)
    wait_for(lambda: "Decay updated" in status(page))


def test_two_concurrent_sessions_are_independent(server, browser):
    url, sessions = server
    ctx1, ctx2 = browser.new_context(), browser.new_context()
    p1, p2 = ctx1.new_page(), ctx2.new_page()
    open_app(p1, url)
    d1 = sessions[-1]
    open_app(p2, url)
    d2 = sessions[-1]
    s2 = spans(p2)
    p1.locator(".rm-key-pad-ky .noUi-base").scroll_into_view_if_needed()  # the sidebar scrolls on its own
    box = p1.locator(".rm-key-pad-ky .noUi-base").bounding_box()
    p1.mouse.click(box["x"] + 0.9 * box["width"], box["y"] + box["height"] / 2)
    wait_for(lambda: spans(p1) != s2)
    time.sleep(0.5)
    assert spans(p2) == s2 and d2.state.config["pad.ky"] == 120e6
    assert d1.state.config["pad.ky"] > 120e6
    ctx1.close()
    ctx2.close()


DASHED_JS = """() => { let n = 0;
  for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.type === "Line") {
      const dash = m.line_dash && m.line_dash.value !== undefined ? m.line_dash.value
                                                                  : m.line_dash;
      if (dash && dash.length) n += 1; }
  return n; }"""


def test_pinned_reference_is_drawn_dashed_and_differences_listed(server, page):
    url, sessions = server
    open_app(page, url)
    dash = sessions[-1]
    assert page.evaluate(DASHED_JS) == 0
    page.locator(".rm-pin button").click()
    wait_for(lambda: dash.state.reference is not None)
    # 7 reference waves dashed in each of the two dispersion panels
    wait_for(lambda: page.evaluate(DASHED_JS) >= 14)
    page.locator(".rm-key-rail-profile select").select_option("56E1")
    wait_for(lambda: dash.state.config["rail.profile"] == "56E1")
    assert dash.state.differences() == [("rail.profile", "60E1", "56E1")]
    page.locator(".rm-diff table").wait_for(state="attached", timeout=10000)
    assert "rail.profile" in page.locator(".rm-diff table").inner_text()


def _bokeh_session(dash):
    context = dash._doc.session_context if dash._doc is not None else None
    return context.session if context is not None else None


def test_a_session_is_held_until_its_page_is_loaded(server, page, monkeypatch):
    """``app.shell.hold_until_loaded``: a page request builds its session before the
    browser connects; under load browsers connected up to a minute later, and Bokeh (which
    discards a session without a connection after 15 s) discarded 8-9 of 20 sessions that
    were then built again. A session whose page has not been loaded is held; once its
    browser has loaded the page the hold ends (a closed page's session goes after Bokeh's
    15 s, as before); a page never loaded is let go after ``FIRST_CONNECT_S``."""
    import urllib.request

    from railmodel.app import shell

    url, sessions = server

    def request_only():  # the page's HTML, no browser behind it: its session is built
        n = len(sessions)
        urllib.request.urlopen(url + "/").read()
        wait_for(lambda: len(sessions) > n and _bokeh_session(sessions[-1]) is not None,
                 what="session built")
        return sessions[-1]

    lone = request_only()
    wait_for(lambda: _bokeh_session(lone).expiration_blocked, what="held")
    open_app(page, url)
    loaded = sessions[-1]
    assert loaded is not lone
    wait_for(lambda: not _bokeh_session(loaded).expiration_blocked, what="released once loaded")
    assert _bokeh_session(lone).expiration_blocked  # still waiting for a browser
    monkeypatch.setattr(shell, "FIRST_CONNECT_S", 1.0)
    never = request_only()
    wait_for(lambda: _bokeh_session(never).expiration_blocked, what="held")
    wait_for(lambda: not _bokeh_session(never).expiration_blocked, timeout=30,
             what="let go after FIRST_CONNECT_S")


def test_the_document_a_page_pulls_is_serialized_off_the_event_loop(server, page,
                                                                     monkeypatch):
    """``app.gate.pull_off_the_loop``: Bokeh 3.9 (Python 3.11, the Docker image) made the
    reply to a page's ``PULL-DOC`` (the whole document, serialized) on the event loop:
    2.1-2.7 s of it in a loop log of the 20-page load test, ``/liveness`` waiting.
    The reply is made in a thread without an event loop (as Bokeh 3.10 does itself) and
    the page gets its whole document: its first view drawn from it."""
    import asyncio
    import threading

    from bokeh.protocol.messages.pull_doc_reply import pull_doc_reply

    made = []
    create = pull_doc_reply.create.__func__

    def recording(cls, request_id, document, **metadata):
        try:
            asyncio.get_running_loop()
            made.append("loop")
        except RuntimeError:  # no loop runs in this thread
            made.append(threading.current_thread().name)
        return create(cls, request_id, document, **metadata)

    monkeypatch.setattr(pull_doc_reply, "create", classmethod(recording))
    url, _ = server
    open_app(page, url)  # its cut-on markers came with the document
    assert made and "loop" not in made, made


def test_a_page_takes_the_dashboard_built_ahead_and_its_link_applies(server, page):
    """``app.main.build_spare``: the next session's dashboard is built while the session
    gate is idle (a page request then only applies its URL query and makes the Bokeh
    models: 0.2-0.5 s less on the first plot's path). The page's session takes it, with
    its link's values applied, and the next one is built after it: no two sessions share
    one."""
    import math

    from railmodel.app import main

    url, sessions = server
    wait_for(lambda: main._SPARE, what="a dashboard built ahead")
    ahead = main._SPARE[0][0]
    open_ready(page, url, "?preset=thesis-bibloc&pad.ky=3e8")  # its first view drawn
    dash = sessions[-1]
    assert dash is ahead and dash._doc is not None and dash._doc.session_context is not None
    assert dash.state.preset == "thesis-bibloc" and "updated in" in status(page)
    assert math.isclose(dash.state.config.get("pad.ky"), 3e8, rel_tol=1e-12)
    wait_for(lambda: main._SPARE and main._SPARE[0][0] is not ahead,
             what="the next one built ahead")
    assert all(d is not main._SPARE[0][0] for d in sessions)
