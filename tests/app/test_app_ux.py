"""Issue 13 item 5 as Python objects (no browser): mobility points and quantity, the
contact point, named overlays and their table, numeric entries, lock-axes, the
wave-shape animation's frames."""

import math

import holoviews as hv
import numpy as np
import pytest

from railmodel.app import animation, compute, overlays, points, views, viewtools
from railmodel.app.main import Dashboard, VIEW_NAMES
from railmodel.app.state import AppState
from railmodel.config import preset_config
from railmodel.errors import InputError

#: two responses of the same residue sum at the same point: equal to rounding
SAME_RTOL = 1e-12
#: quantities differ by the factor i w (ResponseResult.value): exact up to rounding
KIND_RTOL = 1e-12


def curves(dash, view="Mobility"):
    """{panel title: {label: y values}} of a view as drawn."""
    out = {}
    for p in dash.view_object(view).values():
        title = hv.Store.lookup_options("bokeh", p, "plot").kwargs.get("title", "")
        out.setdefault(title, {}).update({el.label: el.dimension_values(1) for el in p})
    return out


# --- mobility points and quantity ----------------------------------------------------
def test_contact_point_is_pos1_at_zero_offset_and_pos3_at_10_mm():
    """The contact point sits on top of the head at noise.contact_offset: at 0 it is the
    section's pos1 (centreline), at 10 mm pos3 (10 mm off the centreline, Fig. 5.1)."""
    st = AppState()
    grid = (10.0, 5000.0, 120)
    for offset, named in ((0.0, "y@pos1"), (0.010, "y@pos3")):
        st.set_key("noise.contact_offset", offset)
        a = compute.mobility(st.key, grid, "y@contact")["total"]
        b = compute.mobility(st.key, grid, named)["total"]
        np.testing.assert_allclose(a, b, rtol=SAME_RTOL)


def test_contact_point_follows_the_noise_chain_placement():
    from railmodel.config import build_track

    tr = build_track(preset_config("thesis-soft"))
    for height in ("top", "side"):
        cfg = {"noise.contact_offset": -0.012, "noise.contact_height": height}
        v, lat = points.contact_points(tr.section, cfg)
        assert (v.y, v.z) == (tr.section.y_top, -0.012)
        if height == "top":
            assert (lat.y, lat.z) == (tr.section.y_top, -0.012)
        else:  # the side of the head (Fig. 5.1 position 2), on the offset's side
            assert lat.z == pytest.approx(-0.5 * tr.section.head_width)


def test_receptance_mobility_accelerance_differ_by_i_omega():
    st = AppState()
    grid = (10.0, 5000.0, 80)
    r = {k: compute.mobility(st.key, grid, "z@contact", "coupled", k)
         for k in points.QUANTITIES}
    iw = 2j * np.pi * r["mobility"]["frequency"]
    np.testing.assert_allclose(r["mobility"]["total"], iw * r["receptance"]["total"],
                               rtol=KIND_RTOL)
    np.testing.assert_allclose(r["accelerance"]["total"], iw * r["mobility"]["total"],
                               rtol=KIND_RTOL)


def test_chosen_points_and_quantity_drawn_labelled_and_in_the_link(dash):
    dash.tabs.active = VIEW_NAMES.index("Mobility")
    dash.mobility_tools.points.value = ["y@contact", "y@pos1>y@foot"]
    dash.mobility_tools.quantity.value = "accelerance"
    assert dash.state.query()["points"] == "y@contact;y@pos1>y@foot"
    assert dash.state.query()["quantity"] == "accelerance"
    drawn = curves(dash)
    titles = [t for t in drawn if t]
    assert titles == ["Accelerance, " + points.label("y@contact"),
                      "Accelerance, " + points.label("y@pos1>y@foot")]
    want = compute.mobility(dash.state.key, dash._grid(), "y@contact", "coupled",
                            "accelerance")["total"]
    np.testing.assert_allclose(drawn[titles[0]]["coupled"], views.db(want), rtol=SAME_RTOL)
    el = dash.view_object("Mobility").values()[0].values()[0]
    assert el.vdims[0].name == points.y_label("accelerance")
    # the link opens the same view in a fresh session
    other = AppState()
    assert other.load_query(dash.state.query()) is None
    assert (other.points, other.quantity) == (dash.state.points, dash.state.quantity)


def test_contact_offset_slider_moves_the_contact_mobility_only(dash):
    dash.tabs.active = VIEW_NAMES.index("Mobility")
    dash.mobility_tools.points.value = ["y@contact", "y@pos1"]
    before = curves(dash)
    ctl = dash.controls["noise.contact_offset"]
    ctl.slider.value = 15.0  # mm shown
    ctl._changed(None)
    assert dash.state.config["noise.contact_offset"] == pytest.approx(0.015)
    after = curves(dash)
    tc, tp = (f"Mobility, {points.label(s)}" for s in ("y@contact", "y@pos1"))
    assert np.max(np.abs(after[tc]["coupled"] - before[tc]["coupled"])) > 0.1  # dB
    np.testing.assert_allclose(after[tp]["coupled"], before[tp]["coupled"], rtol=SAME_RTOL)


@pytest.mark.parametrize("bad", ["", "y@nowhere",
                                 ";".join(list(points.SPECS)[:points.MAX_POINTS + 1])])
def test_bad_points_in_a_link_named_and_the_rest_applied(bad):
    st = AppState()
    err = st.load_query({"points": bad, "pad.ky": "300e6"})
    assert err and "points" in err
    assert st.config["pad.ky"] == 300e6 and st.points == points.join(points.DEFAULT)


def test_no_point_chosen_is_refused_and_the_widget_goes_back(dash):
    dash.mobility_tools.points.value = []
    assert "points" in dash.state.errors["mobility"]
    assert dash.mobility_tools.points.value == list(points.DEFAULT)
    assert dash.mobility_tools.error.visible


# --- named overlays -------------------------------------------------------------------
def test_two_named_overlays_drawn_and_tabled_then_one_removed(dash):
    dash.tabs.active = VIEW_NAMES.index("Mobility")
    name = "soft <img src=x onerror=alert(1)>"
    dash.overlay_tools.name.value = name
    dash.overlay_tools.add.clicks += 1
    key_soft = dash.state.key
    dash.controls["pad.ky"].entry.value = 600.0  # MN/m
    dash.overlay_tools.add_named("stiff")
    dash.controls["pad.ky"].entry.value = 200.0
    assert dash.overlays.names() == [name, "stiff"]
    drawn = curves(dash)
    title = "Mobility, " + points.label("y@pos1")
    assert {name, "stiff"} <= set(drawn[title])
    want = compute.mobility(key_soft, dash._grid(), "y@pos1")["total"]
    np.testing.assert_allclose(drawn[title][name], views.db(want), rtol=SAME_RTOL)
    html = dash.overlay_table.object
    assert "<img" not in html and "&lt;img src=x onerror=alert(1)&gt;" in html
    header, rows = overlays.table_rows(dash.state.config, dash.overlays.snapshot())
    assert header == ["", "current", name, "stiff"]
    by = {r[0]: r for r in rows}
    assert by["pad.ky"][1:] == ["200 MN/m", "120 MN/m", "600 MN/m"]
    # cut-ons: values and differences from the current configuration
    cur = compute.cuton(dash.state.key)
    stiff = compute.cuton(dash.overlays.snapshot()[1][2])
    fi = float(cur["frequency_hz"][list(cur["wave"]).index("i")])
    fs = float(stiff["frequency_hz"][list(stiff["wave"]).index("i")])
    assert by["cut-on i (Hz)"][1] == f"{fi:.1f}"
    assert by["cut-on i (Hz)"][3] == f"{fs:.1f} ({fs - fi:+.1f})"
    if compute.noise_available():
        lc = compute.noise(dash.state.key).overall_dba["total"]
        ls = compute.noise(dash.overlays.snapshot()[1][2]).overall_dba["total"]
        assert by["overall total dB(A)"][3] == f"{ls:.1f} ({ls - lc:+.1f})"
    dash.overlay_tools.choice.value = name
    dash.overlay_tools.remove.clicks += 1
    assert dash.overlays.names() == ["stiff"]
    assert name not in set(curves(dash)[title])
    assert "&lt;img" not in dash.overlay_table.object


def test_overlays_on_decay_and_noise_views(dash):
    dash.overlays.add("a", dash.state)
    dash.state.set_key("pad.ky", 500e6)
    dec = dash.view_object("Decay").values()
    # per wave, EN 15461 vertical/lateral (the overlay's), ISO 3095 margins (this track's only)
    assert [sum(el.label == "a" for el in p) for p in dec] == [0, 1, 1, 0, 0]
    if compute.noise_available():
        assert sum(el.label == "a" for el in dash.view_object("Noise").values()[0]) == 1


@pytest.mark.parametrize("name, why", [("", "printable"), ("x" * 41, "printable"),
                                       ("a\x00b", "printable"), ("first", "not used")])
def test_overlay_names_checked(name, why):
    ov = overlays.Overlays()
    st = AppState()
    assert ov.add("first", st) is None
    err = ov.add(name, st)
    assert err and why in err and ov.names() == ["first"]


def test_at_most_five_overlays():
    ov, st = overlays.Overlays(), AppState()
    for i in range(overlays.MAX_OVERLAYS):
        assert ov.add(f"v{i}", st) is None
    assert "at most" in ov.add("one more", st)
    assert len({o["color"] for o in ov.items}) == overlays.MAX_OVERLAYS


# --- numeric entries -------------------------------------------------------------------
def test_numeric_entry_sets_the_slider_state_and_link(dash):
    ctl = dash.controls["pad.ky"]
    assert ctl.entry.value == 120.0  # MN/m, the preset's 120e6 N/m
    ctl.entry.value = 250.0
    assert dash.state.config["pad.ky"] == 250e6
    assert 10 ** ctl.slider.value == pytest.approx(250.0, rel=1e-12)
    assert dash.state.query()["pad.ky"] == "250000000.0"
    # the slider moved: the entry follows, rounded to 6 significant digits
    ctl.slider.value = math.log10(333.3333333)
    ctl._changed(None)
    assert ctl.entry.value == 333.333
    # out of range: the message, and slider and entry go back
    ctl.entry.value = 5e6
    assert "pad.ky" in dash.state.errors["pad.ky"]
    assert ctl.entry.value == 333.333 and dash.state.config["pad.ky"] == pytest.approx(
        333.3333333e6)


def test_numeric_entry_in_display_units_of_a_linear_slider(dash):
    ctl = dash.controls["noise.contact_offset"]
    ctl.entry.value = -12.5  # mm
    assert dash.state.config["noise.contact_offset"] == -0.0125
    assert ctl.slider.value == -12.5


# --- lock axes -------------------------------------------------------------------------
def test_lock_axes_keeps_ranges_through_a_slider_step(drawn):
    _, d = drawn("Mobility")
    pane = d.panes["Mobility"]
    r0 = viewtools.figure_ranges(pane)
    assert len(r0) == 6 and all(r0)
    d.controls["pad.ky"].entry.value = 900.0
    r1 = viewtools.figure_ranges(pane)
    assert r1 != r0  # unlocked: the axes follow the data
    d.axis_lock.widget.value = True
    d.controls["pad.ky"].entry.value = 40.0
    assert viewtools.figure_ranges(pane) == r1
    d.axis_lock.widget.value = False
    d.controls["pad.ky"].entry.value = 300.0
    assert viewtools.figure_ranges(pane) != r1


# --- animation -------------------------------------------------------------------------
def test_animation_frames_are_the_server_plot_at_every_phase(dash):
    """The browser's frame at phase p (frame_xy, the JS formula) is the outline the
    server draws at p (views.shapes_plot), to the frame data's rounding."""
    st = dash.state
    st.set_key("pad.ky", 300e6)
    dash.state.pin()
    st.set_key("pad.ky", 100e6)
    f = round(st.shape_frequency, 6)
    frames = dash._shape_frames()
    assert [p["name"] for p in frames["paths"]][:2] == ["rm-anim-0", "rm-anim-ref-0"]
    for deg in (0.0, 75.0, 180.0, 300.0):
        plot = views.shapes_plot(compute.shapes(st.key, f), st.shape_scale,
                                 np.radians(deg), compute.shapes(
                                     tuple(sorted(st.reference["config"].items())), f))
        for j, panel in enumerate(plot.values()):
            paths = [el for el in panel if isinstance(el, hv.Path)]
            want = {f"rm-anim-{j}": paths[-1], f"rm-anim-ref-{j}": paths[1]}
            for i, p in enumerate(frames["paths"]):
                if p["name"] in want:
                    x, y = animation.frame_xy(frames, i, np.radians(deg))
                    el = want[p["name"]]
                    np.testing.assert_allclose(x, el.dimension_values(0), rtol=0,
                                               atol=2 * animation.ROUND_M)
                    np.testing.assert_allclose(y, el.dimension_values(1), rtol=0,
                                               atol=2 * animation.ROUND_M)


def test_play_sends_frames_once_and_stop_draws_the_phase_it_stopped_at(dash):
    dash.tabs.active = VIEW_NAMES.index("Wave shapes")
    n = len(dash.timings)
    dash.animator.playing = True  # what the browser's Play button sends
    assert len(dash.animator.frames["paths"]) == 7 and len(dash.timings) == n
    y1 = np.array(dash.animator.frames["paths"][0]["yr"])
    dash.animator.phase = 90.0  # the browser stops at 90 degrees
    dash.animator.playing = False
    assert dash.phase.value == 90 and len(dash.timings) == n + 1
    # the shapes change while stopped: stale frames are dropped, Play sends fresh ones
    dash.shape_scale.value = 2.0
    dash._set_shape(None)
    assert dash.animator.frames == {}
    dash.animator.playing = True
    y2 = np.array(dash.animator.frames["paths"][0]["yr"])
    assert np.max(np.abs(y1)) > 0.005  # m: 15 % of the rail height, scale 1
    np.testing.assert_allclose(y2, 2 * y1, rtol=0, atol=3 * animation.ROUND_M)
    # another tab shown: the animation stops
    dash.tabs.active = VIEW_NAMES.index("Mobility")
    assert dash.animator.playing is False


# --- uploads of the noise chain's files --------------------------------------------------
EXAMPLES = __import__("os").path.join(__import__("os").path.dirname(__file__), "..", "..",
                                      "assets", "examples")


@pytest.mark.skipif(not compute.noise_available(), reason="railmodel.noise not importable")
@pytest.mark.parametrize("key, bad, good", [
    ("noise.modal_wheel_file", b"frequency_hz,damping_ratio\n1,2\n", "modal_wheel.csv"),
    ("noise.vertical_decay_file", b"frequency_hz,decay_db_per_m\n100,-1\n",
     "synthetic_tdr_vertical.csv"),
    ("noise.lateral_decay_file", b"\x00\x01", "synthetic_tdr_lateral.csv")])
def test_noise_file_upload_read_at_once_bad_named_good_kept(key, bad, good):
    """A noise-chain file is read when it arrives (its reader, through railmodel.files):
    a bad one gets its message by the control (naming the upload, no server path) and
    the configuration keeps its value; a good one is set."""
    import os

    d = Dashboard()
    d._file_for_key(key, "bad.csv", bad)
    msg = d.state.errors[key]
    assert "bad.csv" in msg and "/tmp" not in msg and "railmodel-uploads" not in msg
    assert d.state.config[key] in (None, "none")
    with open(os.path.join(EXAMPLES, good), "rb") as fh:
        d._file_for_key(key, good, fh.read())
    assert key not in d.state.errors
    assert str(d.state.config[key]).startswith("upload:") and d.state.config[key].endswith(
        good)


@pytest.mark.skipif(not compute.noise_available(), reason="railmodel.noise not importable")
def test_noise_overlay_drawn_as_the_view_draws_the_total(dash):
    """An overlay of the current configuration lies on the view's own total SPL curve
    (same bands, same A-weighting), whichever weighting is shown."""
    dash.overlays.add("same", dash.state)
    for weighted in (True, False):
        dash.noise_aweight.value = weighted
        panel = dash.view_object("Noise").values()[0]
        total = next(el for el in panel if el.label.startswith("total"))
        same = next(el for el in panel if el.label == "same")
        assert same.vdims[0].name == total.vdims[0].name
        np.testing.assert_allclose(same.dimension_values(1), total.dimension_values(1),
                                   rtol=SAME_RTOL)
