"""Issue 13: named overlays on the Dispersion and Wave shapes views, and carried in a
shared link (the URL query), as Python objects (no browser)."""

import json

import holoviews as hv
import numpy as np
import pytest
from bokeh.models import ColumnDataSource, Legend

from railmodel.app import animation, compute, compute_extra, overlays, periodic_view
from railmodel.app.main import Dashboard, VIEW_NAMES
from railmodel.app.state import AppState, overlay_query, parse_overlay_query
from railmodel.config import preset_config

#: the drawn values are the computed arrays (no arithmetic between): equal to rounding
SAME_RTOL = 1e-12
EVIL = "soft; <img src=x onerror=alert(1)> \\ pad"


def add(dash, name, **changes):
    """An overlay of the current configuration with ``changes`` (SI), then back."""
    before = dict(dash.state.config)
    for k, v in changes.items():
        assert dash.state.set_key(k, v) is None
    assert dash.overlay_tools.add_named(name) is None
    for k in changes:
        dash.state.set_key(k, before[k])
    return dash.overlays.snapshot()[-1][2]


def opened(query) -> Dashboard:
    """A new session opened at ``query`` (what Dashboard.start does with the URL's)."""
    d = Dashboard()
    d.state.load_query(query)
    d._sync_controls()
    d._stale = set(VIEW_NAMES)
    d._refresh()
    return d


# --- the link -------------------------------------------------------------------------
def test_overlays_round_trip_through_the_link(dash):
    dash.state.set_key("pad.ky", 300e6)  # the link's own configuration is not the preset's
    add(dash, EVIL, **{"pad.ky": 60e6, "pad.eta_y": 0.3})
    add(dash, "stiff ballast", **{"ballast.ky": 400e6})
    q = dash.state.query()
    assert q["pad.ky"] == "300000000.0"
    # compact: the name, then only the keys where the overlay differs from the link's
    assert q["overlay1"].split(";pad.ky=")[1] == "60000000.0;pad.eta_y=0.3"
    assert q["overlay2"] == "stiff ballast;ballast.ky=400000000.0"
    other = opened(q)
    assert other.state.errors == {}
    assert other.state.config == dash.state.config
    assert other.overlays.names() == [EVIL, "stiff ballast"]
    assert other.overlays.snapshot() == dash.overlays.snapshot()  # names, colours, configs
    assert other.state.query() == q  # the restored session writes the same link
    # the difference table of the opened link: the names escaped, the overlays' values
    html = other.overlay_table.object
    assert "&lt;img src=x" in html and "<img" not in html and "60 MN/m" in html


def test_removing_an_overlay_updates_the_link(dash):
    add(dash, "a", **{"pad.ky": 60e6})
    add(dash, "b", **{"pad.ky": 600e6})
    dash.overlays.remove("a")
    q = dash.state.query()
    assert q["overlay1"] == "b;pad.ky=600000000.0" and "overlay2" not in q
    dash.overlays.clear()
    assert not any(k.startswith("overlay") for k in dash.state.query())


@pytest.mark.parametrize("entry, why", [
    ("", "overlay name"),
    ("x" * 41, "overlay name"),
    ("bad;pad.ky=-5", "pad.ky"),
    ("bad;no.such.key=3", "a configuration key"),
    ("bad;pad.ky", "KEY=VALUE"),
    ("bad;rail.outline=/etc/passwd", "rail.outline"),
    ("bad;support.type=<script>alert(1)</script>", "support.type"),
])
def test_a_bad_overlay_in_a_link_is_left_out_with_a_message_near_the_plots(entry, why):
    good = "fine;pad.ky=60000000.0"
    d = Dashboard()
    d.start()
    d.state.load_query({"pad.ky": "300e6", "overlay1": entry, "overlay2": good})
    d._on_errors()
    assert d.state.config["pad.ky"] == 300e6  # the rest of the link applied
    assert d.overlays.names() == ["fine"]
    text = d.state.errors["url"]
    assert "overlay1" in text and why in text and "left out" in text
    assert d.message.visible and "<script" not in d.message.object
    assert "<img" not in d.message.object
    assert "overlay2" not in text


def test_at_most_five_overlays_from_a_link_and_duplicate_names_refused():
    st = AppState()
    q = {f"overlay{i}": f"o{i};pad.ky={50e6 + i * 1e6!r}" for i in range(1, 7)}
    q["overlay7"] = "o1;pad.ky=70000000.0"
    items, msgs = parse_overlay_query(q, st.config)
    assert [n for n, _ in items] == [f"o{i}" for i in range(1, 6)]
    assert len(msgs) == 2 and "at most 5" in msgs[0] and "overlay6" in msgs[0]
    assert overlay_query(items, st.config)["overlay5"] == "o5;pad.ky=55000000.0"


def test_escaped_separators_round_trip():
    cfg = preset_config("thesis-soft")
    name = "a;b\\c;;"
    q = overlay_query([(name, {**cfg, "pad.ky": 7e7})], cfg)
    items, msgs = parse_overlay_query(q, cfg)
    assert msgs == [] and items == [(name, {**cfg, "pad.ky": 7e7})]


def test_overlays_saved_with_the_configuration_and_loaded_back(dash):
    add(dash, EVIL, **{"pad.ky": 60e6})
    add(dash, "curved", **{"curvature_radius": 300.0})
    doc = json.loads(dash.state.to_json())
    assert doc["overlays"] == [{"name": EVIL, "config": {"pad.ky": 60e6}},
                               {"name": "curved", "config": {"curvature_radius": 300.0}}]
    other = Dashboard()
    assert other.state.load_json(dash.state.to_json()) is None
    assert other.overlays.snapshot() == dash.overlays.snapshot()
    # a file without overlays leaves them; the CLI reads the file (it ignores overlays)
    assert other.state.load_json(json.dumps({"config": {"pad.ky": 3e8}})) is None
    assert other.overlays.names() == [EVIL, "curved"]
    from railmodel.configfile import parse_config_document

    assert parse_config_document(dash.state.to_json())[1] == dash.state.config


@pytest.mark.parametrize("entries, why", [
    ([{"name": "x", "config": {"pad.ky": -1}}], "overlays[0] (x)"),
    ([{"name": "", "config": {}}], "overlay name"),
    ([{"name": "x", "config": {"rail.outline": "/etc/passwd"}}], "rail.outline"),
    ("soft", "overlays"),
    ([{"name": f"o{i}"} for i in range(6)], "at most 5"),
])
def test_a_saved_file_with_a_bad_overlay_is_refused_whole(dash, entries, why):
    text = json.dumps({"config": {"pad.ky": 3e8}, "overlays": entries})
    err = dash.state.load_json(text)
    assert err and why in err and dash.state.errors["load"] == err
    assert dash.state.config["pad.ky"] == 120e6 and dash.overlays.names() == []


def test_every_kind_of_value_round_trips_in_an_overlay_entry():
    """Choices, none (the default), an infinite radius and booleans: the overlay read
    back from its link entry is the configuration it was made from."""
    st = AppState()
    st.set_key("curvature_radius", 300.0)
    st.set_key("pad.width", 0.15)
    cfg = {**st.config, "model.torsion": False, "curvature_radius": float("inf"),
           "pad.width": None, "support.type": "bibloc"}
    q = overlay_query([("x", cfg)], st.config)
    assert set(q["overlay1"].split(";")[1:]) == {
        "support.type=bibloc", "pad.width=none", "curvature_radius=inf",
        "model.torsion=False"}
    assert parse_overlay_query(q, st.config) == ([("x", cfg)], [])


# --- Dispersion and Wave shapes -------------------------------------------------------
def test_dispersion_draws_each_overlays_waves_under_one_legend_entry(dash):
    key = add(dash, "soft", **{"pad.ky": 60e6})
    obj = dash.view_object("Dispersion")
    w = compute.waves(key, dash._grid())
    for i, part in enumerate((np.abs(w.xi.real), -w.xi.imag)):
        mine = [el for el in obj.values()[i] if el.label == "soft"]
        assert len(mine) == len(w.labels)
        for el, j in zip(mine, range(len(w.labels))):
            assert el.opts.get().kwargs["line_dash"] == "dashdot"
            want = np.where(part[:, j] > 1e-6, part[:, j], np.nan)
            np.testing.assert_allclose(el.dimension_values(1), want, rtol=SAME_RTOL)
    fig = hv.render(obj, backend="bokeh")
    for leg in fig.select({"type": Legend}):
        entries = [it for it in leg.items if it.label.value == "soft"]
        assert len(entries) == 1 and len(entries[0].renderers) == len(w.labels)


def test_dispersion_overlay_on_periodic_track_is_its_bloch_waves(dash):
    dash.controls["support.layout"].widget.value = "periodic"
    key = add(dash, "stiff", **{"pad.ky": 500e6})
    assert compute_extra.periodic(key)
    obj = dash.view_object("Dispersion")
    f, labels, re_, _ = periodic_view._wavenumbers(compute_extra.bloch(key, dash._grid()))
    mine = [el for el in obj.values()[0] if el.label == "stiff"]
    assert len(mine) == len(labels)
    np.testing.assert_allclose(mine[0].dimension_values(1),
                               np.where(re_[:, 0] > 1e-6, re_[:, 0], np.nan),
                               rtol=SAME_RTOL)


def test_wave_shapes_draw_the_overlays_outline_of_the_same_wave(dash):
    key = add(dash, "soft", **{"pad.ky": 60e6})
    dash.phase.value = 90
    st = dash.state
    f = round(st.shape_frequency, 6)
    mine, theirs = compute.shapes(st.key, f), compute.shapes(key, f)
    obj = dash.view_object("Wave shapes", phase=90.0)
    closed = lambda a: np.append(a, a[:1])  # noqa: E731
    for j, panel in enumerate(obj.values()):
        paths = [el for el in panel if isinstance(el, hv.Path)]
        assert [p.label for p in paths] == ["", "soft", ""]
        assert panel.opts.get().kwargs.get("show_legend") is False  # no legend over the rail
        u = theirs["u"][theirs["labels"].index(mine["labels"][j])]
        k = st.shape_scale * 0.15 * np.ptp(theirs["y"]) / np.max(np.abs(u))
        d = np.real(u * np.exp(1j * np.pi / 2))
        np.testing.assert_allclose(paths[1].dimension_values(0),
                                   closed(theirs["z"] + k * d[:, 1]), rtol=SAME_RTOL)
        np.testing.assert_allclose(paths[1].dimension_values(1),
                                   closed(-(theirs["y"] + k * d[:, 0])), rtol=SAME_RTOL)


@pytest.mark.parametrize("layout", ["continuous", "periodic"])
def test_animation_frames_of_the_overlays_are_the_drawn_outlines(dash, layout):
    """The browser's frame at phase p of each overlay's (and the reference's and this
    track's) outline is the path the server draws at p; on periodic supports the Bloch
    waves' (the frames were the continuous track's shapes there)."""
    dash.controls["support.layout"].widget.value = layout
    dash.state.pin()
    add(dash, "soft", **{"pad.ky": 60e6})
    dash.state.set_key("pad.ky", 300e6)
    frames = dash._shape_frames()
    names = [p["name"] for p in frames["paths"]]
    assert names[:3] == ["rm-anim-0", "rm-anim-ref-0", animation.overlay_source("soft", 0)]
    for deg in (0.0, 135.0):
        obj = dash.view_object("Wave shapes", phase=deg)
        for j, panel in enumerate(obj.values()):
            paths = [el for el in panel if isinstance(el, hv.Path)]
            assert [p.label for p in paths] == ["", "soft", "", ""]
            want = {f"rm-anim-{j}": paths[3], f"rm-anim-ref-{j}": paths[2],
                    animation.overlay_source("soft", j): paths[1]}
            for i, p in enumerate(frames["paths"]):
                if p["name"] in want:
                    x, y = animation.frame_xy(frames, i, np.radians(deg))
                    el = want.pop(p["name"])
                    np.testing.assert_allclose(x, el.dimension_values(0), rtol=0,
                                               atol=2 * animation.ROUND_M)
                    np.testing.assert_allclose(y, el.dimension_values(1), rtol=0,
                                               atol=2 * animation.ROUND_M)
            assert want == {}, want


def test_animation_names_the_reference_path_with_overlays_drawn(drawn):
    """With a pinned reference and two overlays, the browser's animation finds this
    track's, the reference's and each overlay's displaced outlines (app.animation names
    their sources)."""
    doc, d = drawn("Wave shapes")
    d.state.pin()
    add(d, "a", **{"pad.ky": 60e6})
    add(d, "b", **{"pad.ky": 600e6})
    d.state.set_key("pad.ky", 300e6)
    frames = d._shape_frames()
    srcs = {m.name: m for m in doc.select({"type": ColumnDataSource}) if m.name}
    for i, p in enumerate(frames["paths"]):
        x, y = animation.frame_xy(frames, i, 0.0)
        src = srcs[p["name"]]
        np.testing.assert_allclose(np.asarray(src.data["xs"][0]), x, rtol=0,
                                   atol=2 * animation.ROUND_M)
    assert {p["name"] for p in frames["paths"]} >= {
        "rm-anim-0", "rm-anim-ref-0", animation.overlay_source("a", 0),
        animation.overlay_source("b", 0)}


def test_overlays_keep_their_colours_between_views(dash):
    add(dash, "soft", **{"pad.ky": 60e6})
    color = dash.overlays.items[0]["color"]
    for view in ("Dispersion", "Mobility", "Wave shapes"):
        els = [el for el in dash.view_object(view).traverse(lambda x: x, [hv.Curve, hv.Path])
               if el.label == "soft"]
        assert els and {el.opts.get().kwargs["color"] for el in els} == {color}, view
    assert color == overlays.COLORS[0]


@pytest.mark.parametrize("layout, n_overlays", [("periodic", 0), ("periodic", 4),
                                                ("continuous", 5)])
def test_legends_fit_their_panels_with_overlays(dash, layout, n_overlays):
    """A right-hand legend longer than its frame is drawn past it, over the toolbar (the
    periodic Dispersion view's 11 entries did): legends get compact items and columns so
    that their rows fit the frame."""
    from railmodel.app import views

    dash.controls["support.layout"].widget.value = layout
    for i in range(n_overlays):
        add(dash, f"pad {i}", **{"pad.ky": (60 + 100 * i) * 1e6})
    for view in ("Dispersion", "Decay", "Noise"):
        obj = dash.view_object(view)
        fig = hv.render(obj, backend="bokeh")
        legends = [leg for leg in fig.select({"type": Legend}) if leg.items]
        shown = 0
        for panel in obj.values():
            n = views.legend_entries(panel)
            opts = hv.Store.lookup_options("bokeh", panel, "plot").kwargs
            if not n or opts.get("show_legend") is False:
                continue
            cols = opts.get("legend_cols") or 1
            rows = -(-n // cols)
            item = views.LEGEND_ITEM_PX if opts.get("legend_cols") else 23
            assert rows * item + 20 <= opts["height"] - views._PANEL_CHROME_PX + 20, \
                (view, n, cols)
            shown += 1
        assert len(legends) == shown, view  # none hidden (HoloViews' legend_limit)
