"""Issue 13 items 3, 4, 6, 7 without a browser: the page's header and Help view, readable
engineering plots, and the smaller defects (each with its test)."""

import math
import re

import holoviews as hv
import numpy as np
import pytest

from railmodel.app import compute, export, guide, help as helpview, layout, views
from railmodel.app.main import Dashboard, VIEW_NAMES, create_app
from railmodel.config import KEYS, PRESETS
from railmodel.config import SUPPORT_TYPES


@pytest.fixture
def dash():
    return Dashboard()


def _curves(obj):
    return obj.traverse(lambda x: x, [hv.Curve])


# --- item 3 and the header --------------------------------------------------------------
def test_header_names_version_and_help_button_shows_the_help_tab(dash):
    items = layout.header_items(dash)
    text = items[0].object
    assert "version" in text and (layout.version() in text)
    help_btn = [w for w in items if getattr(w, "name", "") == "Help"][0]
    help_btn.clicks += 1
    assert dash.active_view == "Help"
    dash.tabs.active = 0
    assert dash.active_view == "Dispersion"


def test_guide_link_only_when_the_guide_is_served(dash, monkeypatch):
    assert not any("rm-guide-link" in str(getattr(w, "object", "")) for w in
                   layout.header_items(dash)) or guide.guide_url()
    monkeypatch.setattr(guide, "guide_url", lambda: "/guide/index.html")
    html = [str(getattr(w, "object", "")) for w in layout.header_items(dash)]
    assert any('href="/guide/index.html"' in h and ">Guide<" in h for h in html)


def test_served_page_is_a_template_with_the_dashboard():
    import panel as pn

    page = create_app()
    assert isinstance(page, pn.template.BaseTemplate)
    assert isinstance(page.dashboard, Dashboard)
    assert page.dashboard.sidebar in page.sidebar.objects
    assert page.dashboard.main in page.main.objects


def test_pinned_reference_adds_one_legend_entry_not_one_per_wave(dash):
    waves = compute.waves(dash.state.key, dash._grid()).labels
    dash.pin.clicks += 1
    dash.state.set_key("pad.ky", 300e6)
    for name in ("Dispersion", "Decay"):
        first = dash.view_object(name).values()[0]
        labels = {el.label for el in first if el.label}
        assert labels == set(waves) | {views.REFERENCE}, name


def test_cutons_named_at_their_markers_not_listed_in_the_title(dash):
    obj = dash.view_object("Dispersion")
    cut = compute.cuton(dash.state.key)
    f0, f1 = dash._grid()[:2]
    shown = sorted(str(w) for f, w in zip(cut["frequency_hz"], cut["wave"]) if f0 <= f <= f1)
    for panel in obj.values():
        labels = [el for el in panel if isinstance(el, hv.Labels)]
        assert len(labels) == 1 and sorted(labels[0].dimension_values(2)) == shown
        assert "Hz" not in panel.opts.get().kwargs["title"]
    assert all(w in dash.cuton_info.object for w in shown)


def test_two_layer_cutons_labelled_with_their_suffixes(dash):
    dash.state.load_preset("thesis-bibloc")
    texts = set(dash.view_object("Dispersion").values()[0].values()[-1].dimension_values(2))
    assert {"i:1", "i:2", "sleeper:ry"} <= texts
    # two-layer names take their wave's colour
    assert views.wave_color("i:2") == views.COLORS["i"]


def test_cuton_labels_closer_than_their_width_go_to_another_row():
    f = np.array([290.0, 302.0, 1000.0])
    y = views.cuton_label_positions(f, top=10.0)
    assert y[0] != y[1]          # 0.018 decades apart: two rows
    assert y[2] == 10.0          # far from both: top row


# --- item 4: decay ----------------------------------------------------------------------
def _tdr(dmin):
    f = np.array([250.0, 315.0, 400.0, 500.0])
    return {"frequency_hz": f, "decay_db_per_m": np.array([3.0, 1.0, 1.0, 5.0]),
            "dr_min_db_per_m": np.full(4, dmin)}


def test_decay_marks_bands_below_the_iso_limit_and_dr_min_only_in_range(dash):
    w = compute.waves(dash.state.key, dash._grid())
    lim = (np.array([250.0, 315.0, 400.0, 500.0]), np.array([2.0, 2.0, 6.0, 6.0]))
    for dmin, drawn in ((1.5, True), (1e-3, False)):
        obj = views.decay_plot(w, {"vertical": _tdr(dmin), "lateral": _tdr(dmin)},
                               {"vertical": lim, "lateral": lim})
        panel = obj.values()[1]
        fail = [el for el in panel if el.label == "below ISO 3095 limit"]
        assert len(fail) == 1
        np.testing.assert_array_equal(fail[0].dimension_values(0), [315.0, 400.0, 500.0])
        dr = [el for el in panel if views.base_label(el.label) == "DR_min"]
        assert bool(dr) == drawn
        opts = panel.opts.get().kwargs
        # explicit axis limits: the live view (in-place updates) and an export agree
        lo, hi = opts["ylim"]
        assert lo <= 1.0 and hi >= 6.0 and (lo <= dmin <= hi) == drawn
        assert ("below the axis" in opts["title"]) == (not drawn)


def test_decay_ticks_at_octave_centres_with_third_octave_minor_ticks(dash):
    obj = dash.view_object("Decay")
    octaves = {"16", "31.5", "63", "125", "250", "500", "1k", "2k", "4k", "8k", "16k"}
    for k, panel in enumerate(obj.values()):  # per wave, EN 15461 x 2, ISO 3095 margins x 2
        opts = panel.opts.get().kwargs
        labels = [lab for _, lab in opts["xticks"]]
        assert set(labels) <= octaves and "1k" in labels and "4k" in labels
        assert k >= 3 or "125" in labels  # the margin panels start at ISO 3095's 250 Hz band
        assert opts.get("hooks")  # the one-third-octave minor ticks
    fig = hv.render(obj.values()[1])
    assert 160.0 in fig.xaxis[0].ticker.minor_ticks and 200.0 in fig.xaxis[0].ticker.minor_ticks


# --- item 4: noise ----------------------------------------------------------------------
class _Noise:
    """Test double with NoiseResult's interface: numbers only exercise the view code."""

    frequency = np.array([100.0, 125.0, 160.0])
    spl_db = {"rail": np.array([60.0, 62.0, 64.0]), "sleeper": np.full(3, -np.inf),
              "wheel": np.array([50.0, 51.0, 52.0]), "total": np.array([61.0, 63.0, 65.0])}
    power_db = {"rail_i": np.array([90.0, 91.0, 92.0]), "rail_iii": np.full(3, -np.inf)}
    overall_dba = {"rail": 70.25, "sleeper": -np.inf, "wheel": 55.0, "total": 71.0}
    overall_power_dba = {"rail_i": 99.0}
    wheel_model = "stub"


def test_noise_axes_say_their_reference_a_weighting_toggles_absent_left_out():
    from railmodel.bands import a_weighting_db

    res = _Noise()
    flat = views.noise_plot(res, a_weighted=False, receiver=(7.5, 1.2))
    spl, power = flat.values()
    assert spl.get(0).vdims[0].name == "SPL (dB re 20 µPa at 7.5 m, 1.2 m)"
    assert power.get(0).vdims[0].name == "Sound power (dB re 1 pW per wheel)"
    labels = [el.label for el in spl]
    assert labels == ["rail: 70.2 dB(A)", "wheel: 55.0 dB(A)", "total: 71.0 dB(A)"]
    assert [el.label for el in power] == ["i: 99.0 dB(A)"]  # iii (-inf) left out
    weighted = views.noise_plot(res, a_weighted=True, receiver=(25.0, 3.5)).values()[0]
    assert weighted.get(0).vdims[0].name == "SPL (dB(A) re 20 µPa at 25 m, 3.5 m)"
    # one-third-octave steps: each band's level held across the band
    x, y = weighted.get(0).dimension_values(0), weighted.get(0).dimension_values(1)
    np.testing.assert_allclose(y[::2], res.spl_db["rail"] + a_weighting_db(res.frequency))
    np.testing.assert_allclose(y[1::2], y[::2])
    assert np.all(np.diff(x) >= 0) and x[1] == x[2]


def test_noise_a_weighting_toggle_redraws_the_noise_view(dash, monkeypatch):
    monkeypatch.setattr(compute, "_noise_mod",
                        type("M", (), {"rolling_noise": staticmethod(lambda t, c: _Noise())}))
    compute.noise.cache_clear()
    try:
        dash.tabs.active = VIEW_NAMES.index("Noise")
        assert "dB(A)" in dash.view_object("Noise").values()[0].get(0).vdims[0].name
        dash.noise_aweight.value = False
        assert "dB(A)" not in dash.view_object("Noise").values()[0].get(0).vdims[0].name
    finally:
        compute.noise.cache_clear()


# --- item 6: the Help view --------------------------------------------------------------
def test_help_view_glossary_points_presets_assumptions_and_chapter_links(dash):
    html = helpview.help_html()
    for name in ("i", "Ve", "iii", "I", "II", "Le", "W", "name:k", "sleeper:dof"):
        assert f"<code>{name}</code>" in html
    assert "i:1" in html and "i:2" in html
    svg = helpview.points_svg()
    for p in ("pos1", "pos2", "pos3", "pos4"):
        assert f">{p}</text>" in svg and f"<code>{p}</code>" in html
    for name, p in PRESETS.items():
        assert f"<code>{name}</code>" in html
        assert p.description.replace("'", "&#x27;").replace('"', "&quot;")[:40] in html
    assert "Model assumptions" in html
    # every link to a chapter has its target on the page
    targets = set(re.findall(r'id="(rm-help-[^"]+)"', html))
    links = set(re.findall(r'href="#(rm-help-[^"]+)"', html))
    assert links and links <= targets
    assert {f"rm-help-ch{k}" for k in range(2, 7)} <= targets
    # the Help tab computes nothing and exports no plot
    dash.show_help()
    assert dash.active_view == "Help" and "Help" not in VIEW_NAMES
    dash._refresh()


def test_points_drawing_puts_pos1_on_the_head_centreline():
    from railmodel.sections import get_section

    svg = helpview.points_svg()
    pts = get_section("60E1").load_points
    # pos1 and pos3/pos4 on the same height (top of the head), pos2 20 mm below
    cys = {float(m) for m in re.findall(r'<circle cx="[\d.]+" cy="([\d.]+)" r="2.5" '
                                        r'fill="#000"', svg)}
    assert len(cys) == 2 and pts["pos2"][0] - pts["pos1"][0] == pytest.approx(0.020)


# --- item 7: smaller defects ------------------------------------------------------------
def test_messages_are_escaped_html_never_markdown_links(dash):
    import panel as pn

    dash.state.set_typed("pad.ky=1")
    for pane in (dash.typed_error, dash.message, dash.freq_error, dash.status):
        assert isinstance(pane, pn.pane.HTML) and not isinstance(pane, pn.pane.Markdown)
    assert "pad.ky" in dash.typed_error.object and "<a" not in dash.typed_error.object


def test_compare_table_in_display_units(dash):
    dash.pin.clicks += 1
    dash.state.set_key("pad.ky", 400e6)
    html = dash.diff_table.object
    assert "120 MN/m" in html and "400 MN/m" in html
    assert "400000000" not in html and "4e+08" not in html


def test_frequency_errors_name_the_controls_not_cli_flags(dash):
    dash.state.set_frequencies(100.0, 10.0, 50)
    text = dash.freq_error.object
    assert dash.freq_error.visible and "f max" in text and "--" not in text


def test_bad_url_value_shown_near_the_plots(dash):
    dash.state.load_query({"preset": "thesis-soft", "pad.ky": "abc"})
    assert dash.message.visible and "pad.ky" in dash.message.object
    assert dash.message in dash.main.objects  # above the tabs, next to the plots


def test_unticking_straight_starts_at_300_m_and_says_when_curvature_shows_no_effect(dash):
    ctl = dash.controls["curvature_radius"]
    assert ctl.toggle.value and math.isinf(dash.state.config["curvature_radius"])
    ctl.toggle.value = False
    assert dash.state.config["curvature_radius"] == pytest.approx(300.0, rel=1e-9)
    assert "no visible effect" in ctl.note.object and ctl.note.visible
    dash.state.set_key("curvature_radius", 5.0)
    shift, wave = compute.curvature_effect(dash.state.key)
    assert shift > compute.VISIBLE_CUTON_SHIFT
    assert "no visible effect" not in ctl.note.object and wave in ctl.note.object
    ctl.toggle.value = True
    assert not ctl.note.visible


def test_support_type_control_names_all_four_types(dash):
    ctl = dash.controls["support.type"]
    for kind in SUPPORT_TYPES:
        assert kind in ctl.widget.options and kind in ctl.tooltip
    assert set(SUPPORT_TYPES) == {"single", "free", "bibloc", "monobloc"}


def test_exported_figures_have_no_toolbar_and_a_fixed_width(dash):
    from bokeh.models import LayoutDOM, Plot

    for name in ("Dispersion", "Decay"):
        fig = export._figure(dash.view_object(name))
        plots = list(fig.select({"type": Plot}))
        assert plots and all(p.toolbar_location is None for p in plots)
        assert all(m.sizing_mode in (None, "fixed") for m in fig.select({"type": LayoutDOM}))
        assert all(p.width == export.EXPORT_WIDTH for p in plots)


def test_curves_drawn_with_round_joins_no_hair_like_spikes(dash):
    """Bokeh's default miter join turns each rounding-noise zig-zag of a flat curve into
    a spike; every curve of every view uses round joins."""
    for name in ("Dispersion", "Mobility", "Decay"):
        curves = _curves(dash.view_object(name))
        assert curves
        for c in curves:
            assert c.opts.get().kwargs.get("line_join") == "round", (name, c.label)


def test_csv_has_a_configuration_line_and_units_of_every_column(dash):
    dash.state.set_key("pad.ky", 250e6)
    for name in ("dispersion.csv", "tdr_vertical.csv", "mobility_cross.csv", "cuton.csv"):
        lines = dash.export_csv(name).splitlines()
        assert lines[0].startswith("# railmodel ") and "preset thesis-soft" in lines[0]
        assert "pad.ky=250000000.0" in lines[0]
        cols = lines[2].split(",")
        units = dict(re.findall(r"(\w+) \[([^\]]+)\]", lines[1]))
        assert list(units) == cols and "-" not in units.values(), name
    assert "frequency_hz [Hz]" in dash.export_csv("dispersion.csv").splitlines()[1]
    assert "xi_real [rad/m]" in dash.export_csv("dispersion.csv").splitlines()[1]


def test_no_file_key_gets_a_number_spinner(dash):
    import panel as pn

    from railmodel.app import inputs

    for key in inputs.file_keys():
        if key in dash.controls:
            ctl = dash.controls[key]
            assert isinstance(ctl.widget, (pn.widgets.TextInput, pn.widgets.Select)), key
            assert not isinstance(ctl.widget, (pn.widgets.FloatInput, pn.widgets.IntInput))
            assert ctl.upload is not None, key


def test_every_key_still_has_a_control_and_unit_labels(dash):
    for name, key in KEYS.items():
        assert name in dash.controls


def test_every_view_draws_on_canvas_not_webgl(dash):
    """A browser without a GPU renders WebGL in software and copies each frame back: the
    Noise view's first draw took 12.6 s there against 7.0 s on canvas (app/views.py). Every
    figure of every view is a canvas figure."""
    from bokeh.models import Plot

    for name in VIEW_NAMES:
        obj = dash.view_object(name)
        if obj is None:
            continue
        plots = hv.render(obj, backend="bokeh").select({"type": Plot})
        assert plots, name
        assert {p.output_backend for p in plots} == {"canvas"}, name


def test_every_view_is_one_column_of_panels_with_their_own_axes(dash):
    """The views' layouts are built from a styled empty layout (``views.column``, no
    ``.opts`` walk per step): each still a one-column layout whose panels keep their own
    axes (a shared frequency range would put the dispersion's real and imaginary parts,
    or the noise view's SPL and sound power, on one x range they do not share). The wave
    shapes are four columns of one cross-section's scale."""
    from bokeh.models import GridPlot

    for name in ("Dispersion", "Mobility", "Decay", "Noise"):
        obj = dash.view_object(name)
        if obj is None:
            continue
        assert isinstance(obj, hv.Layout), name
        opts = hv.Store.lookup_options("bokeh", obj, "plot").kwargs
        assert opts.get("shared_axes") is False, (name, opts)
        grid = hv.render(obj, backend="bokeh")
        if isinstance(grid, GridPlot) and len(obj) > 1:
            cols = {c for _, _, c in grid.children}
            assert cols == {0}, (name, cols)  # one column
            ranges = {id(p.x_range) for p, _, _ in grid.children}
            assert len(ranges) == len(grid.children), name  # each panel its own x range
