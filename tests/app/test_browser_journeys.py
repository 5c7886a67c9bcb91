"""Issue 13 journeys in the browser: tabs revisited, links on every preset, per-wave axes,
the busy indicator, a second session live while one computes; screenshots of each view."""

import os
import time
import urllib.parse

import pytest

pytest.importorskip("playwright")

from railmodel.app import compute  # noqa: E402
from railmodel.app.main import VIEW_NAMES  # noqa: E402
from railmodel.config import PRESETS, preset_config  # noqa: E402

from .test_browser import open_ready, spans, status, tab, wait_for  # noqa: E402

#: the plotted cut-on marker is the computed eigenfrequency (double precision)
SPAN_RTOL = 1e-9
#: a slider step of another session while one opens a monobloc preset (issue 13: journey
#: check with a generous bound, the benchmark measures the p50)
OTHER_STEP_S = 1.0

#: every data source of the page: (number of rows, sum of the finite numbers of the
#: numeric columns rounded) -- equal for equal plots
DATA_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models) {
    if (m.type !== "ColumnDataSource") continue;
    let rows = 0, sum = 0;
    for (const [k, v] of Object.entries(m.data)) {
      const a = Array.from(v.length !== undefined ? v : []);
      rows = Math.max(rows, a.length);
      for (const x of a) if (typeof x === "number" && isFinite(x)) sum += x; }
    if (rows) out.push([rows, Number(sum.toPrecision(9))]); }
  return out.sort((a, b) => a[0] - b[0] || a[1] - b[1]); }"""


def view_visible(page, name):
    if name == "Help":
        return page.locator(".rm-help-glossary").first.is_visible()
    css = f".rm-view-{name.split()[-1].lower()} canvas"
    loc = page.locator(css)
    return loc.count() > 0 and any(c.is_visible() for c in loc.all())


def show(page, dash, name):
    tab(page, name)
    if name == "Help":  # static: nothing computed
        wait_for(lambda: dash.active_view == "Help", timeout=30)
        page.locator(".rm-help-glossary").first.wait_for(state="visible", timeout=30000)
        return
    wait_for(lambda: dash.active_view == name and name not in dash._stale
             and dash._pending is None, timeout=120)
    wait_for(lambda: view_visible(page, name), timeout=30, what=name)


@pytest.mark.slow  # 60-75 s (CI runs it with the slow cases)
def test_every_tab_back_and_forth_three_times_equal_to_a_fresh_render(server, page, browser,
                                                                      artifacts):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    order = [n for n in VIEW_NAMES if n != "Noise" or compute.noise_available()] + ["Help"]
    for name in order:
        show(page, dash, name)
        page.screenshot(path=os.path.join(artifacts, f"journey_{name.lower().replace(' ', '_')}.png"))
    first = page.evaluate(DATA_JS)
    for _ in range(3):
        for name in reversed(order):
            show(page, dash, name)
            assert view_visible(page, name)
        for name in order:
            show(page, dash, name)
    assert page.evaluate(DATA_JS) == first
    ctx = browser.new_context()
    fresh = ctx.new_page()
    open_ready(fresh, url)
    d2 = sessions[-1]
    for name in order:
        show(fresh, d2, name)
    assert fresh.evaluate(DATA_JS) == first
    ctx.close()


def _link_case(preset):
    cfg = preset_config(preset)
    if cfg.get("support.type") == "free":
        return "rail.loss_factor", 0.05
    return "pad.ky", round(1.37 * cfg["pad.ky"], -5)


@pytest.mark.slow
@pytest.mark.parametrize("preset", list(PRESETS))
def test_link_with_a_non_default_value_kept_on_every_preset(server, page, preset):
    url, sessions = server
    key, value = _link_case(preset)
    open_ready(page, url, "?" + urllib.parse.urlencode({"preset": preset, key: repr(value)}))
    dash = sessions[-1]
    assert dash.state.preset == preset and dash.state.config[key] == value
    assert dash.controls[key].get() == pytest.approx(value, rel=1e-9)  # the control
    assert dash.preset.value == preset
    wait_for(lambda: f"{key}={repr(value)}" in urllib.parse.unquote(page.url)
             or f"{key}={value}" in urllib.parse.unquote(page.url))  # the address
    expected = [x for x in compute.cuton(dash.state.key)["frequency_hz"]
                if dash.state.fmin <= x <= dash.state.fmax]
    drawn = spans(page)  # the plot: every cut-on marked (in each panel that draws markers)
    assert len(set(drawn)) == len(set(expected))  # degenerate cut-ons share one marker
    for x in expected:
        assert any(abs(s - x) <= SPAN_RTOL * x for s in drawn)
    if preset != "thesis-soft" and key == "pad.ky":
        base = compute.cuton(tuple(sorted(preset_config(preset).items())))["frequency_hz"]
        assert sorted(expected) != sorted(x for x in base
                                          if dash.state.fmin <= x <= dash.state.fmax)


Y_RANGE_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models)
    if (m.type === "Range1d" || m.type === "DataRange1d") out.push([m.start, m.end]);
  return out; }"""


def test_per_wave_on_the_mobility_view_keeps_a_sane_axis(server, page):
    url, sessions = server
    open_ready(page, url, "?per_wave=True")
    dash = sessions[-1]
    assert dash.state.per_wave
    show(page, dash, "Mobility")
    ranges = page.evaluate(Y_RANGE_JS)
    db_ranges = [r for r in ranges if r[0] is not None and r[0] < 0 and r[1] < 100
                 and r[0] > -1000 and r[1] - r[0] > 20]
    assert db_ranges, ranges
    for lo, hi in db_ranges:  # no axis down to the -6000 dB of exact zeros
        assert lo > -400 and hi - lo < 200


def test_busy_indicator_shown_while_a_monobloc_preset_computes(server, page):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    compute.clear()
    page.locator(".rm-preset select").select_option("fishbourne-renewed")
    wait_for(lambda: dash.computing, timeout=30)
    assert "computing" in status(page) or "computing" in dash.status.object
    wait_for(lambda: not dash.computing and "fishbourne-renewed" in status(page), timeout=180)


@pytest.mark.slow
@pytest.mark.xfail(reason="issue 13's 1 s bound is met on this 2-core machine (median 0.25 s "
                   "on 2026-12-22); CI's machine took 61 s for the five-view browser test "
                   "that takes 11 s here (its caches cold, its cores slower), so there it "
                   "may not be: reported either way", strict=False)
def test_other_session_stays_live_while_one_opens_a_monobloc_preset(server, browser):
    url, sessions = server
    c1, c2 = browser.new_context(), browser.new_context()
    p1, p2 = c1.new_page(), c2.new_page()
    open_ready(p1, url)
    open_ready(p2, url)
    d2 = sessions[-1]
    compute.clear()
    p1.locator(".rm-preset select").select_option("southampton")
    steps = []
    p2.locator(".rm-key-pad-ky .noUi-base").scroll_into_view_if_needed()  # the sidebar scrolls on its own
    box = p2.locator(".rm-key-pad-ky .noUi-base").bounding_box()
    for i in range(4):
        # noUiSlider ignores a click on its track while the last one's 300 ms animation
        # runs (its "tap" state): the steps now draw faster than that, and the third click,
        # given at once, was dropped by the slider (nothing sent; the test had waited for it
        # 20-60 s and been marked as a timing failure). The step is timed from the click.
        wait_for(lambda: p2.locator(".rm-key-pad-ky .noUi-state-tap").count() == 0,
                 what="the slider's last click animated")
        before = spans(p2)
        t0 = time.perf_counter()
        p2.mouse.click(box["x"] + (0.3 + 0.1 * i) * box["width"], box["y"] + box["height"] / 2)
        wait_for(lambda: spans(p2) != before, timeout=60)
        steps.append(time.perf_counter() - t0)
    print(f"\nother session's slider steps while one opens southampton: {steps}")
    assert sorted(steps)[len(steps) // 2] < OTHER_STEP_S
    c1.close()
    c2.close()


#: every Plot's legends: where they sit (inside the frame or on a side) and how many
#: entries they have; the toolbar's side
LEGENDS_JS = """() => { const out = [];
  for (const d of Bokeh.documents) for (const m of d.all_models) {
    if (m.type !== "Figure" && m.type !== "Plot") continue;
    const sides = {center: m.center, right: m.right, left: m.left, above: m.above,
                   below: m.below};
    for (const [side, objs] of Object.entries(sides))
      for (const o of objs || []) if (o.type === "Legend")
        out.push({side, items: o.items.length, toolbar: m.toolbar_location,
                  title: m.title ? m.title.text : ""}); }
  return out; }"""


def test_header_help_link_opens_the_help_view(server, page, artifacts):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    page.locator(".rm-help-link button").click()
    wait_for(lambda: dash.active_view == "Help")
    page.locator(".rm-help-glossary").first.wait_for(state="visible", timeout=30000)
    text = page.locator("div.rm-help").first.inner_text()
    for word in ("Wave names", "pos1", "pos4", "Presets", "thesis-soft", "Model assumptions",
                 "Chapter 4"):
        assert word in text
    assert page.locator(".rm-points-svg").count() == 1
    page.screenshot(path=os.path.join(artifacts, "view_help.png"))
    show(page, dash, "Dispersion")  # and back to a plot


def test_pinned_reference_keeps_legends_readable_beside_the_plots(server, page, artifacts):
    url, sessions = server
    open_ready(page, url)
    dash = sessions[-1]
    page.locator(".rm-pin button").click()
    wait_for(lambda: dash.state.reference is not None)
    dash_waves = compute.waves(dash.state.key, dash._grid()).labels
    page.locator(".rm-typed input").fill("pad.ky=300e6")
    page.locator(".rm-typed input").press("Enter")
    wait_for(lambda: dash.state.config["pad.ky"] == 300e6)
    for name in ("Dispersion", "Mobility", "Decay"):
        show(page, dash, name)
        legends = [leg for leg in page.evaluate(LEGENDS_JS) if leg["items"]]  # none: empty
        assert legends, name
        for leg in legends:
            # beside the frame (never over the curves or under the toolbar above it)
            assert leg["side"] == "right", (name, leg)
            # the reference is one entry, not a second copy of every wave
            assert leg["items"] <= len(dash_waves) + 4, (name, leg)
        page.screenshot(path=os.path.join(
            artifacts, f"pinned_{name.lower().replace(' ', '_')}.png"))
    page.locator(".rm-unpin button").click()
    wait_for(lambda: dash.state.reference is None)
