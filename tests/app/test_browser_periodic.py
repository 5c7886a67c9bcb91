"""Issues 9, 12 and 18 in the browser: continuous -> periodic -> continuous with the tabs
revisited and a shared link restoring it all; the damper group opened and a damper mass
set; the CNOSSOS export downloaded; the FE wheel's first solve off the event loop with
the busy indicator, its modes from the disk cache afterwards. Screenshots of every
periodic view go to test-artifacts/."""

import json
import os
import urllib.parse

import holoviews as hv
import numpy as np
import pytest

pytest.importorskip("playwright")

from railmodel import cli  # noqa: E402
from railmodel.app import compute, compute_extra  # noqa: E402
from railmodel.app.main import VIEW_NAMES  # noqa: E402

from .test_browser import open_ready, status, tab, wait_for  # noqa: E402
from .test_browser_journeys import DATA_JS, show, view_visible  # noqa: E402

#: drawn band edges are the band analysis' frequencies (double precision through JSON)
EDGE_RTOL = 1e-9

#: left/right edges of every quad glyph's source (the shaded stop and failing bands)
QUADS_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models) {
    if (m.type !== "ColumnDataSource") continue;
    const k = Object.keys(m.data);
    if (k.includes("left") && k.includes("right"))
      for (let i = 0; i < m.data.left.length; i++) out.push([m.data.left[i], m.data.right[i]]);
  }
  return out.sort((a, b) => a[0] - b[0]); }"""


def select(page, key, value):
    page.locator(f".rm-key-{key.replace('.', '-')} select").select_option(value)


def shot(page, artifacts, name):
    page.screenshot(path=os.path.join(artifacts, name), full_page=True)


def view_data(dash, name):
    """(label, rounded finite data) of every element of the view the session drew."""
    out = []
    for panel in dash._current[name].values():
        for el in (panel.values() if isinstance(panel, hv.Overlay) else [panel]):
            vals = np.concatenate([np.ravel(np.asarray(el.dimension_values(d), dtype=float))
                                   for d in range(min(2, len(el.dimensions())))] or [[]])
            out.append((el.label, tuple(np.round(vals[np.isfinite(vals)], 9))))
    return out


def text_of(page, css):
    """The text of an HTML pane (its paragraphs sit in the pane's shadow root)."""
    return " ".join(page.locator(f"{css} p").all_inner_texts())


def drawn_stop_bands(page):
    return [tuple(q) for q in page.evaluate(QUADS_JS)]


def expected_stop_bands(dash):
    b = compute_extra.bands(dash.state.key)
    f0, f1 = dash.state.fmin, dash.state.fmax
    return sorted((s.lower, s.upper) for s in b.stop_bands if f0 <= s.upper and s.lower <= f1)


def same_edges(drawn, want):
    return len(drawn) >= len(want) and all(
        any(abs(a - x) <= EDGE_RTOL * x and abs(b - y) <= EDGE_RTOL * y for a, b in drawn)
        for x, y in want)


@pytest.mark.slow  # 100-160 s: the longest journey (CI runs it with the slow cases)
def test_continuous_periodic_continuous_with_tabs_revisited_and_a_shared_link(
        server, page, browser, artifacts):
    url, sessions = server
    open_ready(page, url, "?preset=thesis-soft")
    dash = sessions[-1]
    show(page, dash, "Dispersion")
    assert drawn_stop_bands(page) == []
    select(page, "support.layout", "periodic")
    wait_for(lambda: dash.state.config.get("support.layout") == "periodic")
    show(page, dash, "Dispersion")
    want = expected_stop_bands(dash)
    wait_for(lambda: same_edges(drawn_stop_bands(page), want), timeout=60, what="stop bands")
    shot(page, artifacts, "periodic_dispersion.png")
    show(page, dash, "Mobility")
    slider = page.locator(".rm-load-position .noUi-base")
    assert slider.is_visible()
    slider.scroll_into_view_if_needed()
    box = slider.bounding_box()
    page.mouse.click(box["x"] + 0.25 * box["width"], box["y"] + box["height"] / 2)
    wait_for(lambda: compute_extra.contact_position(dash.state.key) is not None)
    x = compute_extra.contact_position(dash.state.key)
    assert 0.1 < x < 0.2  # a quarter of the 0.6 m bay
    show(page, dash, "Mobility")
    labels = {el.label for el in dash._current["Mobility"].values()[0]}
    assert labels == {"mid-span", "above sleeper", "contact position"}
    shot(page, artifacts, "periodic_mobility.png")
    for name in ("Decay", "Wave shapes", "Noise"):
        if name == "Noise" and not compute.noise_available():
            continue
        show(page, dash, name)
        shot(page, artifacts, f"periodic_{name.lower().replace(' ', '_')}.png")
        if name == "Wave shapes":
            assert "Bloch" in text_of(page, ".rm-shape-info")
    # revisit every tab: still drawn, same data as first drawn
    show(page, dash, "Dispersion")
    first = page.evaluate(DATA_JS)
    for name in ("Mobility", "Decay", "Dispersion"):
        show(page, dash, name)
        assert view_visible(page, name)
    assert page.evaluate(DATA_JS) == first
    # the shared link: a new browser context restores layout, position and views
    wait_for(lambda: "support.layout=periodic" in urllib.parse.unquote(page.url))
    link = page.url
    assert "noise.contact_position=" in urllib.parse.unquote(link)
    ctx = browser.new_context()
    other = ctx.new_page()
    open_ready(other, url, "?" + link.split("?", 1)[1])
    d2 = sessions[-1]
    assert d2 is not dash and d2.state.config == dash.state.config
    assert d2.controls["support.layout"].widget.value == "periodic"
    assert d2.load_position.slider.value == pytest.approx(x)
    for name in [n for n in VIEW_NAMES if n != "Noise" or compute.noise_available()]:
        show(other, d2, name)  # the same views as the first session draws
        assert view_data(d2, name) == view_data(dash, name), name
        if name == "Mobility":
            assert other.locator(".rm-load-position .noUi-base").is_visible()
    show(other, d2, "Dispersion")
    assert same_edges(drawn_stop_bands(other), want)
    ctx.close()
    # and back to continuous: no stop bands, no bay slider, the continuous waves
    select(page, "support.layout", "continuous")
    wait_for(lambda: dash.state.config.get("support.layout") == "continuous")
    page.bring_to_front()  # the page of the first session again (the link's page closed)
    page.evaluate("() => window.scrollTo(0, 0)")
    show(page, dash, "Dispersion")
    # (the decay view's failing ISO 3095 bands are quads too: the stop bands must be gone)
    wait_for(lambda: not any(same_edges(drawn_stop_bands(page), [b]) for b in want),
             timeout=60, what="stop bands gone")
    assert not [el for p in dash._current["Dispersion"].values() for el in p
                if isinstance(el, (hv.Rectangles, hv.Segments))]
    show(page, dash, "Mobility")
    assert not page.locator(".rm-load-position .noUi-base").is_visible()
    show(page, dash, "Dispersion")
    shot(page, artifacts, "continuous_again_dispersion.png")


def test_damper_group_opened_and_a_damper_mass_set(server, page, artifacts):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    assert not page.locator(".rm-key-damper-mass .noUi-base").is_visible()  # collapsed
    page.locator(".card-header", has_text="Dampers").first.click()
    base = page.locator(".rm-key-damper-mass .noUi-base")
    wait_for(lambda: base.count() and base.is_visible(), what="damper controls")
    show(page, dash, "Decay")
    def en_vertical():
        return list(dash._current["Decay"].values()[1].values()[0].dimension_values(1))

    before = en_vertical()
    base.scroll_into_view_if_needed()
    box = base.bounding_box()
    page.mouse.click(box["x"] + 0.5 * box["width"], box["y"] + box["height"] / 2)
    wait_for(lambda: dash.state.config.get("damper.mass", 0) > 5.0, what="damper mass")
    m = dash.state.config["damper.mass"]
    assert 8.0 < m < 12.0  # half of the 0-20 kg/m slider
    wait_for(lambda: "updated in" in status(page) and "Decay" not in dash._stale
             and dash._pending is None, timeout=120)
    assert en_vertical() != before
    shot(page, artifacts, "damper_decay.png")


def test_cnossos_export_downloaded(server, page):
    url, sessions = server
    open_ready(page, url, "?pad.ky=200000000.0")
    dash = sessions[-1]
    if not compute.noise_available():
        pytest.skip("railmodel.noise not importable")
    show(page, dash, "Noise")
    with page.expect_download(timeout=120000) as d:
        page.locator(".rm-dl-cnossos button").click()
    text = open(d.value.path(), encoding="utf-8").read()
    assert d.value.suggested_filename == "cnossos_lh.csv"
    assert text == cli.run(["cnossos", "--set", "pad.ky=200e6"])
    assert text.splitlines()[0] == "frequency_hz,lh_tr_db,lh_veh_db"
    with page.expect_download(timeout=120000) as d:
        page.locator(".rm-dl-cnossos-json button").click()
    doc = json.load(open(d.value.path(), encoding="utf-8"))
    assert len(doc["Vehicle"]["Transfer"]["RAILMODEL"]["Spectre"]) == 24


def test_fe_wheel_first_solve_off_the_event_loop_then_from_the_disk_cache(
        server, page, tmp_path, monkeypatch, artifacts):
    """The first FE solve (seconds) runs off the event loop with the busy indicator while
    the page stays live (a tab click is answered); then the modes come from disk. The FE
    wheel is the default: the session opens on a link to the rigid wheel and selects it."""
    if not compute.noise_available():
        pytest.skip("railmodel.noise not importable")
    from railmodel.wheel import modes as wm

    monkeypatch.setenv("RAILMODEL_CACHE", str(tmp_path))
    wm.clear_memory_cache()
    compute_extra.clear()
    compute.noise.cache_clear()
    url, sessions = server
    # the FE wheel is the default: a link to the rigid wheel, so that the session's first
    # noise view does not solve the FE wheel before the select below
    open_ready(page, url, "?noise.wheel_model=rigid")
    dash = sessions[-1]
    show(page, dash, "Noise")
    page.locator(".card-header", has_text="Noise").first.click()
    assert dash.state.config["noise.wheel_model"] == "rigid"  # the link's
    select(page, "noise.wheel_model", "fe")
    # what the user sees, read while the solve runs (about 1-2 s: read after the server's
    # flag, the status could already be the next one on a loaded machine)
    wait_for(lambda: "computing" in status(page), timeout=30, what="busy indicator")
    tab(page, "Dispersion")  # the event loop answers while the wheel is solved
    wait_for(lambda: dash.active_view == "Dispersion", timeout=5, what="tab answered")
    show(page, dash, "Noise")
    wait_for(lambda: "wheel modes" in dash._current["Noise"].values()[0].opts.get()
             .kwargs["title"], timeout=180, what="wheel modes drawn")
    assert list(tmp_path.glob("wheel_modes_*.npz"))
    assert "Wheel share" in text_of(page, ".rm-noise-info")
    shot(page, artifacts, "fe_wheel_noise.png")
    wm.clear_memory_cache()
    compute_extra.clear()
    compute.noise.cache_clear()
    monkeypatch.setattr(wm, "compute_modes", lambda *a, **k: pytest.fail("solved again"))
    v0 = dash.state.config["noise.speed"]
    speed = page.locator(".rm-key-noise-speed .noUi-base")
    speed.scroll_into_view_if_needed()
    speed.scroll_into_view_if_needed()
    box = speed.bounding_box()
    page.mouse.click(box["x"] + 0.7 * box["width"], box["y"] + box["height"] / 2)
    wait_for(lambda: dash.state.config["noise.speed"] != v0, what="speed set")
    wait_for(lambda: "Noise" not in dash._stale and dash._pending is None
             and "Noise updated" in status(page), timeout=120, what="noise redrawn")
    assert dash.active_view == VIEW_NAMES[4]
