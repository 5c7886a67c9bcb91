"""Issue 13 in the browser: a shared link with named overlays opens with them in the
legends and the difference table (a bad entry left out with a message near the plots),
the Mobility view's chosen points download as a CSV, and the Dispersion view on periodic
track shows the continuous-equivalent cut-ons beside the stop bands."""

import os
import urllib.parse

import pytest

pytest.importorskip("playwright")

from railmodel.app import animation, compute, export, views  # noqa: E402

from .test_browser import open_ready, tab, wait_for  # noqa: E402
from .test_browser_ux import RANGES_JS, type_entry  # noqa: E402

#: the text of every legend item of the page
LEGEND_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.type === "LegendItem" && m.label && m.label.value !== undefined)
      out.push(m.label.value);
  return out; }"""

#: the xs of the Bokeh source named ``name`` (none if no such source)
SOURCE_XS_JS = """(name) => { for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.name === name && m.data !== undefined) return Array.from(m.data.xs[0]);
  return null; }"""

NAME = "soft <b>x</b>"


def settled(dash, name):
    wait_for(lambda: dash._pending is None and dash.active_view == name
             and name not in dash._stale, timeout=120)


def test_a_link_with_overlays_opens_with_them_in_legend_and_table(server, page, artifacts):
    url, sessions = server
    query = "?" + urllib.parse.urlencode({
        "pad.ky": "300e6", "overlay1": f"{NAME};pad.ky=60000000.0",
        "overlay2": "broken <i>;pad.ky=-1"})
    dialogs = []
    page.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
    open_ready(page, url, query)
    dash = sessions[-1]
    wait_for(lambda: dash.overlays.names() == [NAME], what="overlay restored")
    assert dash.state.config["pad.ky"] == 300e6
    settled(dash, "Dispersion")
    # the Dispersion legend: one entry for the overlay (all its waves)
    wait_for(lambda: page.evaluate(LEGEND_JS).count(NAME) == 2, what="overlay in legends")
    # the difference table under the views, the name as text
    table = page.locator(".rm-overlay-table table")
    wait_for(lambda: table.count() and NAME in table.inner_text(), what="overlay table")
    assert table.locator("th").all_inner_texts() == ["", "current", NAME]
    assert "60 MN/m" in table.inner_text()
    # the bad entry: left out, said near the plots (as text)
    msg = page.locator(".rm-message p")
    wait_for(lambda: msg.count() and "overlay2" in msg.first.inner_text(), what="message")
    assert "broken <i>" in msg.first.inner_text() and "left out" in msg.first.inner_text()
    page.screenshot(path=os.path.join(artifacts, "ux_overlay_link_dispersion.png"))
    # a change: the address the page writes carries the good overlay, as a difference
    # from the new configuration, and not the bad one
    type_entry(page, "pad.ky", 200)
    wait_for(lambda: dash.state.config["pad.ky"] == 200e6)

    def query():  # as the browser has it now (page.url follows it only lazily)
        return urllib.parse.parse_qs(urllib.parse.urlparse(
            page.evaluate("() => location.href")).query)
    wait_for(lambda: query().get("pad.ky") == ["200000000.0"], what="address rewritten")
    q = query()
    assert q["overlay1"] == [f"{NAME};pad.ky=60000000.0"] and "overlay2" not in q
    tab(page, "Wave shapes")
    settled(dash, "Wave shapes")
    page.wait_for_timeout(1500)  # the figures' last draw
    page.screenshot(path=os.path.join(artifacts, "ux_overlay_link_shapes.png"))
    # Play moves the overlay's outline in the page too
    before = page.evaluate(SOURCE_XS_JS, animation.overlay_source(NAME, 0))
    assert before, "the overlay's outline has its animation name"
    page.locator(".rm-anim-play").click()
    wait_for(lambda: page.evaluate("() => window.rmAnimationFrames || 0") >= 5,
             what="frames")
    wait_for(lambda: page.evaluate(SOURCE_XS_JS, animation.overlay_source(NAME, 0))
             != before, what="overlay outline moved")
    page.locator(".rm-anim-play").click()  # stop
    wait_for(lambda: not dash.animator.playing)
    assert dialogs == []


def test_mobility_view_csv_downloads_the_chosen_quantity(server, page, artifacts):
    url, sessions = server
    open_ready(page, url, "?points=y%40contact%3Bz%40pos2&noise.contact_offset=0.01")
    dash = sessions[-1]
    tab(page, "Mobility")
    settled(dash, "Mobility")
    page.locator(".rm-quantity button", has_text="receptance").click()
    wait_for(lambda: dash.state.quantity == "receptance")
    note = page.locator(".rm-mobility-note p")
    wait_for(lambda: note.count() and "mobility_view.csv" in note.first.inner_text(),
             what="export note")
    settled(dash, "Mobility")
    # the receptance on its own axis (the mobility's range was kept: curves off the axis)
    level = views.db(compute.mobility(dash.state.key, dash._grid(), "y@contact", "coupled",
                                      "receptance")["total"])
    wait_for(lambda: any(r[0] <= level.min() and level.max() <= r[1]
                         for r in page.evaluate(RANGES_JS)), what="receptance axis")
    page.wait_for_timeout(1000)
    page.screenshot(path=os.path.join(artifacts, "ux_mobility_view_csv.png"))
    page.locator(".rm-table-select select").select_option(export.MOBILITY_VIEW_CSV)
    with page.expect_download(timeout=60000) as d:
        page.locator(".rm-dl-csv button").click()
    assert d.value.suggested_filename == export.MOBILITY_VIEW_CSV
    lines = open(d.value.path(), encoding="utf-8").read().splitlines()
    assert "view: mobility view, receptance (m/N)" in lines[0]
    assert "noise.contact_offset=0.01;" in lines[0]
    assert "real_y@contact [m/N]" in lines[1] and "db_z@pos2 [dB re 1 m/N]" in lines[1]
    assert lines[2].split(",")[:5] == ["frequency_hz", "real_y@contact", "imag_y@contact",
                                       "db_y@contact", "phase_deg_y@contact"]
    assert len(lines) == 3 + dash.state.n


def test_periodic_dispersion_shows_continuous_cutons_beside_the_stop_bands(server, page,
                                                                          artifacts):
    url, sessions = server
    open_ready(page, url, "?support.layout=periodic")
    dash = sessions[-1]
    settled(dash, "Dispersion")
    table = page.locator(".rm-cuton-periodic")
    wait_for(lambda: table.count() and "stop bands" in table.inner_text(), what="table")
    heads = table.locator("th").all_inner_texts()
    assert heads[0].startswith("cut-on, continuous equivalent") and \
        heads[2].startswith("stop bands")
    assert "kd=π" in table.inner_text()
    # the table stays inside the view's width (its entries wrap)
    box, tabs = table.bounding_box(), page.locator(".rm-tabs").first.bounding_box()
    assert box["x"] + box["width"] <= tabs["x"] + tabs["width"] + 1
    page.screenshot(path=os.path.join(artifacts, "ux_periodic_cutons.png"))


def test_five_overlays_keep_readable_legends(server, page, artifacts):
    """Five overlays on the Dispersion view: every legend shown (HoloViews hides one of
    more than 25 glyphs), in columns that fit the panel (screenshot judged by eye)."""
    url, sessions = server
    query = {f"overlay{i}": f"pad {i};pad.ky={(60 + 100 * i) * 1e6!r}" for i in range(1, 6)}
    open_ready(page, url, "?" + urllib.parse.urlencode(query))
    dash = sessions[-1]
    wait_for(lambda: len(dash.overlays.names()) == 5)
    settled(dash, "Dispersion")
    wait_for(lambda: all(page.evaluate(LEGEND_JS).count(f"pad {i}") == 2
                         for i in range(1, 6)), what="five overlays in both legends")
    page.wait_for_timeout(1000)
    page.screenshot(path=os.path.join(artifacts, "ux_overlays_five_dispersion.png"))
