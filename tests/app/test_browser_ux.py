"""Issue 13 item 5 in the browser: mobility points and quantity with the contact offset,
named overlays and their table, numeric entries, lock-axes, uploads of rail outline,
modal wheel and measured decay, the wave-shape animation played in the page."""

import os
import time
import urllib.parse

import numpy as np
import pytest

pytest.importorskip("playwright")

from railmodel.app import compute, points, views  # noqa: E402

from .test_browser import open_ready, status, tab, wait_for  # noqa: E402

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "assets", "examples")
#: plotted values are the computed ones sent as float64
PLOT_RTOL = 1e-9

#: every ColumnDataSource column named `col`: list of arrays
COLUMN_JS = """(col) => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.type === "ColumnDataSource" && m.data[col] !== undefined)
      out.push(Array.from(m.data[col]));
  return out; }"""
#: (start, end) of every Range1d of the page, sorted
RANGES_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.type === "Range1d") out.push([m.start, m.end]);
  return out.sort((a, b) => a[0] - b[0] || a[1] - b[1]); }"""


def settled(dash, name=None):
    wait_for(lambda: dash._pending is None and dash.active_view not in dash._stale
             and (name is None or dash.active_view == name), timeout=120)


def show(page, dash, name):
    tab(page, name)
    settled(dash, name)


def ranges_settled(page, dash, quiet_s=1.0, timeout=60):
    """The browser's Range1d list once the server computes nothing and the list has not
    changed for ``quiet_s`` (a view's last update can reach the page after the server
    is done with it: taken earlier, the list is not yet the drawn one)."""
    t0, last, since = time.time(), None, time.time()
    while time.time() - t0 < timeout:
        cur = page.evaluate(RANGES_JS)
        if cur != last or dash._pending is not None:
            last, since = cur, time.time()
        elif time.time() - since >= quiet_s:
            return cur
        time.sleep(0.1)
    raise AssertionError("the axis ranges kept changing")


def open_card(page, title):
    page.locator(".card-header", has_text=title).first.click()


def type_entry(page, key, value):
    loc = page.locator(f".rm-entry-{key.replace('.', '-')} input")
    loc.fill(str(value))
    loc.press("Enter")


def columns(page, col):
    return page.evaluate(COLUMN_JS, col)


def has_curve(page, col, values, rtol=PLOT_RTOL):
    v = np.asarray(values, float)
    for arr in columns(page, col):
        a = np.asarray([np.nan if x is None else x for x in arr], float)
        if a.shape == v.shape and np.allclose(a, v, rtol=rtol, atol=0, equal_nan=True):
            return True
    return False


def test_choose_contact_point_and_quantity_then_move_the_contact_offset(server, page,
                                                                        artifacts):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    show(page, dash, "Mobility")
    page.locator(".rm-quantity button", has_text="receptance").click()
    wait_for(lambda: dash.state.quantity == "receptance")
    box = page.locator(".rm-mobility-points input").first
    box.click()
    box.fill("vertical at the contact")
    page.keyboard.press("Enter")
    wait_for(lambda: "y@contact" in points.split(dash.state.points))
    settled(dash, "Mobility")
    col = points.y_label("receptance")

    def contact_curve():
        r = compute.mobility(dash.state.key, dash._grid(), "y@contact", "coupled",
                             "receptance")
        return views.db(r["total"])

    wait_for(lambda: has_curve(page, col, contact_curve()), what="contact receptance")
    before = contact_curve()
    open_card(page, "Noise")
    handle = page.locator(".rm-key-noise-contact_offset .noUi-handle").first
    handle.focus()
    for _ in range(40):
        handle.press("ArrowRight")
    wait_for(lambda: dash.state.config["noise.contact_offset"] > 0.0075)
    # the drawn curve is the one of the offset the session holds once the key presses
    # have all arrived (some may still be on their way when the threshold is passed: a
    # curve taken then was drawn over by the last presses' and never seen)
    wait_for(lambda: dash._pending is None and has_curve(page, col, contact_curve()),
             timeout=120, what="moved contact receptance")
    after = contact_curve()
    assert np.max(np.abs(after - before)) > 0.05  # dB: the contact moved
    q = urllib.parse.parse_qs(urllib.parse.urlparse(page.url).query)
    assert q["quantity"] == ["receptance"] and "y@contact" in q["points"][0]
    page.screenshot(path=os.path.join(artifacts, "ux_mobility_contact.png"))


def test_two_named_overlays_difference_table_then_remove_one(server, page, artifacts):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    show(page, dash, "Mobility")
    evil = "soft <img src=x onerror=alert(1)>"
    dialogs = []
    page.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
    for name, ky in ((evil, 60), ("stiff", 700)):
        type_entry(page, "pad.ky", ky)
        wait_for(lambda: dash.state.config["pad.ky"] == ky * 1e6)
        page.locator(".rm-overlay-name input").fill(name)
        page.locator(".rm-overlay-add button").click()
        wait_for(lambda: name in dash.overlays.names())
    type_entry(page, "pad.ky", 200)
    wait_for(lambda: dash.state.config["pad.ky"] == 200e6)
    settled(dash, "Mobility")
    table = page.locator(".rm-overlay-table table")
    wait_for(lambda: table.count() and "stiff" in table.inner_text())
    heads = table.locator("th").all_inner_texts()
    assert heads == ["", "current", evil, "stiff"]  # the name shown as text
    text = table.inner_text()
    assert "60 MN/m" in text and "700 MN/m" in text and "200 MN/m" in text
    assert "cut-on i (Hz)" in text
    if compute.noise_available():
        assert "overall total dB(A)" in text
    # each overlay's curve is drawn: the stiff pad's point mobility
    col = points.y_label("mobility")
    key = dash.overlays.snapshot()[1][2]
    want = views.db(compute.mobility(key, dash._grid(), "y@pos1")["total"])
    wait_for(lambda: has_curve(page, col, want), what="overlay curve")
    page.screenshot(path=os.path.join(artifacts, "ux_overlays.png"))
    page.locator(".rm-overlay-select select").select_option(label=evil)
    page.locator(".rm-overlay-remove button").click()
    wait_for(lambda: dash.overlays.names() == ["stiff"])
    settled(dash, "Mobility")
    wait_for(lambda: table.locator("th").all_inner_texts()
             == ["", "current", "stiff"])
    assert dialogs == []


def test_typed_value_in_the_slider_the_plot_and_the_link(server, page):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    show(page, dash, "Mobility")
    type_entry(page, "pad.ky", 345.6)
    wait_for(lambda: dash.state.config["pad.ky"] == 345.6e6)
    # the slider: its handle's value (log10 of MN/m) and the server's widget
    slider_js = """() => { for (const d of Bokeh.documents) for (const m of d.all_models)
        if (m.type === "Slider" && (m.css_classes || []).includes("rm-key-pad-ky"))
          return m.value; return null; }"""
    wait_for(lambda: abs(10 ** page.evaluate(slider_js) / 345.6 - 1) < 1e-12,
             what="the slider model in the page")
    assert 10 ** dash.controls["pad.ky"].slider.value == pytest.approx(345.6, rel=1e-12)
    settled(dash, "Mobility")
    want = views.db(compute.mobility(dash.state.key, dash._grid(), "y@pos1")["total"])
    wait_for(lambda: has_curve(page, points.y_label("mobility"), want), what="typed value")
    wait_for(lambda: "pad.ky=345600000.0" in page.url)
    # a value out of range: the message by the control, the last good value kept
    type_entry(page, "pad.ky", 1e9)
    wait_for(lambda: "pad.ky" in _errors(page), what="out-of-range message")
    assert dash.state.config["pad.ky"] == 345.6e6
    wait_for(lambda: page.locator(".rm-entry-pad-ky input").input_value() == "345.6")


def test_lock_axes_then_a_slider_step_keeps_the_axis_ranges(server, page):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    show(page, dash, "Mobility")
    page.locator(".rm-lock-axes input").check()
    wait_for(lambda: dash.axis_lock.locked)
    before = ranges_settled(page, dash)
    data_before = columns(page, points.y_label("mobility"))
    type_entry(page, "pad.ky", 900)
    wait_for(lambda: dash.state.config["pad.ky"] == 900e6)
    settled(dash, "Mobility")
    wait_for(lambda: columns(page, points.y_label("mobility")) != data_before,
             what="new data")
    time.sleep(0.5)
    assert page.evaluate(RANGES_JS) == before
    page.locator(".rm-lock-axes input").uncheck()
    wait_for(lambda: not dash.axis_lock.locked)
    type_entry(page, "pad.ky", 30)
    settled(dash, "Mobility")
    wait_for(lambda: page.evaluate(RANGES_JS) != before, what="axes follow again")


def _upload(page, key, path=None, name=None, data=None):
    loc = page.locator(f".rm-upload-{key.replace('.', '-')} input[type=file]")
    if path is not None:
        loc.set_input_files(path, timeout=120000)
    else:
        loc.set_input_files({"name": name, "mimeType": "text/csv", "buffer": data},
                            timeout=120000)


def _errors(page) -> str:
    return " ".join(page.locator(".rm-error p").all_inner_texts())


@pytest.mark.slow
def test_uploads_rail_outline_modal_wheel_and_measured_decay(server, page):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    # a bad outline first: the message names the key, the session goes on
    _upload(page, "rail.outline", name="bad.csv", data=b"lateral_mm,vertical_up_mm\n1,x\n")
    wait_for(lambda: "rail.outline" in _errors(page), what="outline message")
    assert not str(dash.state.config.get("rail.outline") or "").startswith("upload:")
    _upload(page, "rail.outline", path=os.path.join(EXAMPLES, "rail_outline_mm.csv"))
    wait_for(lambda: str(dash.state.config.get("rail.outline")).startswith("upload:"))
    settled(dash)
    wait_for(lambda: "updated in" in status(page), timeout=120)
    assert "⚠" not in status(page)  # the track from the uploaded outline was computed
    # back to the shipped 60E1 outline (its radiation is the noise chain's)
    page.locator(".rm-key-rail-outline input").fill("none")
    page.locator(".rm-key-rail-outline input").press("Enter")
    wait_for(lambda: dash.state.config.get("rail.outline") in (None, "", "none"))
    open_card(page, "Noise")
    _upload(page, "noise.modal_wheel_file", name="w.csv",
            data=b"frequency_hz,damping_ratio\n1,2\n")
    wait_for(lambda: "noise.modal_wheel_file" in _errors(page), what="modal message")
    _upload(page, "noise.modal_wheel_file", path=os.path.join(EXAMPLES, "modal_wheel.csv"))
    wait_for(lambda: str(dash.state.config["noise.modal_wheel_file"]).startswith("upload:"))
    page.locator(".rm-key-noise-wheel_model select").select_option("modal")
    wait_for(lambda: dash.state.config["noise.wheel_model"] == "modal")
    _upload(page, "noise.vertical_decay_file", name="d.csv",
            data=b"frequency_hz,decay_db_per_m\n100,-1\n")
    wait_for(lambda: "noise.vertical_decay_file" in _errors(page), what="decay message")
    _upload(page, "noise.vertical_decay_file",
            path=os.path.join(EXAMPLES, "synthetic_tdr_vertical.csv"))
    wait_for(lambda: str(dash.state.config["noise.vertical_decay_file"]).startswith(
        "upload:"))
    if compute.noise_available():
        show(page, dash, "Noise")
        wait_for(lambda: "modal" in " ".join(page.locator(".rm-noise-info p")
                                              .all_inner_texts()), timeout=120)
        res = compute.noise(dash.state.key)
        assert "modal" in res.wheel_model
    # the session goes on: a slider step still updates the view
    n = len(dash.timings)
    type_entry(page, "pad.ky", 250)
    wait_for(lambda: len(dash.timings) > n, timeout=120)


def test_animation_plays_in_the_page_without_a_round_trip_per_frame(server, page,
                                                                    artifacts):
    url, sessions = server
    sent = []
    page.on("websocket", lambda ws: ws.on("framesent", lambda payload: sent.append(
        (time.time(), len(payload)))))
    open_ready(page, url)
    dash = sessions[-1]
    show(page, dash, "Wave shapes")
    anim = page.locator(".rm-animator [data-ticks]").first
    ticks = lambda: page.evaluate("() => window.rmAnimationFrames || 0")  # noqa: E731
    xs0 = columns(page, "xs")
    n_built = len(dash.timings)
    page.locator(".rm-anim-play").click()
    wait_for(lambda: dash.animator.playing and dash.animator.frames.get("paths"))
    wait_for(lambda: ticks() >= 3, what="first frames")
    t0, k0, m0 = time.time(), ticks(), len(sent)
    t_end = time.time() + 60
    while ticks() < k0 + 20 and time.time() < t_end:
        time.sleep(0.5)
    assert ticks() >= k0 + 20, (ticks(), anim.get_attribute("data-playing"),
                                dash.animator.playing, dash.active_view)
    frames, messages = ticks() - k0, len(sent) - m0
    assert frames >= 20 and messages <= 1, (frames, messages)  # no message per frame
    assert len(dash.timings) == n_built  # no server-side redraw while playing
    assert columns(page, "xs") != xs0  # the drawn outlines move
    page.screenshot(path=os.path.join(artifacts, "ux_animation.png"))
    # the browser tab is hidden: the animation stops (and says so to the server once)
    page.evaluate("""() => {
        Object.defineProperty(document, "hidden", {value: true, configurable: true});
        Object.defineProperty(document, "visibilityState", {value: "hidden",
                                                            configurable: true});
        document.dispatchEvent(new Event("visibilitychange")); }""")
    wait_for(lambda: not dash.animator.playing, what="stopped on hidden tab")
    k1 = ticks()
    time.sleep(1.0)
    assert ticks() == k1
    assert anim.get_attribute("data-playing") == "0"
    # the server draws the phase the browser stopped at
    assert dash.phase.value == pytest.approx(dash.animator.phase, abs=7.5)
    print(f"animation: {frames} frames, {messages} websocket messages in "
          f"{time.time() - t0:.1f} s (under load)")


def test_no_sidebar_label_is_cut_with_every_card_and_law_open(server, page, artifacts):
    """Issue 13 item 3: sidebar labels wrap, none is cut. Every card open on a track with a
    Zener pad, a power-law preload and per-bay dampers (their long labels shown): no
    slider title or widget label of the page is wider than its box (a cut label overflows it)."""
    open_ready(page, server[0], "?pad.frequency_law=zener&pad.preload_law=power:1.5"
               "&support.layout=periodic&damper.layout=per_bay")
    for title in ("Model", "Classical", "Noise", "Dampers", "Wheel"):
        open_card(page, title)
    page.locator(".rm-key-damper-bay_position").first.wait_for(state="attached",
                                                                timeout=30000)
    time.sleep(1.0)
    cut = page.evaluate("""() => { const out = [];
      const visit = (root) => {
        for (const el of root.querySelectorAll('*')) {
          if (el.shadowRoot) visit(el.shadowRoot);
          if (!(el.matches('.bk-slider-title') || el.tagName === 'LABEL')) continue;
          if (!el.offsetParent || !el.textContent.trim()) continue;
          if (el.scrollWidth > el.clientWidth + 1) out.push(el.textContent.trim()); } };
      visit(document); return out; }""")
    titles = page.evaluate("""() => { let n = 0; const visit = (root) => {
        for (const el of root.querySelectorAll('*')) { if (el.shadowRoot) visit(el.shadowRoot);
          if (el.matches('.bk-slider-title') && el.offsetParent) n += 1; } };
      visit(document); return n; }""")
    page.locator(".rm-key-pad-zener_frequency").first.scroll_into_view_if_needed()
    page.screenshot(path=os.path.join(artifacts, "sidebar_pad_laws_open.png"))
    assert titles > 30  # the check saw the open cards' sliders
    assert cut == []
