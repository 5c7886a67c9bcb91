"""App-as-object tests: each control changes the right results (no browser).

The dashboard is driven through its widgets and its headless state
(:class:`app.state.AppState`); results are read from the HoloViews objects
it would draw and from its exports.
"""

import json
import math

import holoviews as hv
import numpy as np
import pytest

from railmodel.app import compute, views
from railmodel.app.main import Dashboard, VIEW_NAMES, _Control, parse_measured_csv
from railmodel.app.state import AppState
from railmodel import cli
from railmodel.config import KEYS, Key
from railmodel.errors import InputError

#: cut-on frequencies are eigenvalues of a 7x7 problem: double-precision agreement
EIG_RTOL = 1e-9
#: the app's CSV must equal the CLI's numbers (issue 4 acceptance, relative 1e-9)
CSV_RTOL = 1e-9


def plotted_cutons(dash) -> dict:
    """Cut-on markers (VLine x) of the drawn dispersion plot."""
    layout = dash.view_object("Dispersion")
    overlay = layout.values()[0]
    return sorted(el.data for el in overlay if isinstance(el, hv.VLine))


def vertical_cuton(dash) -> float:
    c = compute.cuton(dash.state.key)
    return float(c["frequency_hz"][list(c["wave"]).index("i")])


def test_pad_ky_times_4_doubles_vertical_cuton_with_centroid_support(dash):
    """Support at the centroid: the vertical (wave i) cut-on is sqrt(k_y / (s rho A)) / 2 pi
    (thesis Section 3.5), so 4x pad.ky doubles it; driven through the pad.ky slider."""
    dash.controls["support.location"].widget.value = "centroid"
    f0 = vertical_cuton(dash)
    ctl = dash.controls["pad.ky"]
    ctl.slider.value = math.log10(4 * 120.0)  # MN/m shown, log slider
    ctl._changed(None)  # value_throttled is what the browser sends on release
    assert dash.state.config["pad.ky"] == pytest.approx(480e6, rel=1e-12)
    f1 = vertical_cuton(dash)
    assert f1 / f0 == pytest.approx(2.0, rel=EIG_RTOL)
    assert any(abs(x - f1) < 1e-9 * f1 for x in plotted_cutons(dash))


def test_pad_kz_changes_lateral_not_vertical_cuton(dash):
    """Lateral pad stiffness raises the cut-ons of the coupled lateral/torsion pair I and II,
    not the vertical wave i's (the lateral pad acts on u_z and, at the foot, theta_x only;
    thesis Section 3.6)."""
    c0 = compute.cuton(dash.state.key)
    dash.state.set_key("pad.kz", 160e6)
    c1 = compute.cuton(dash.state.key)
    get = lambda c, w: float(c["frequency_hz"][list(c["wave"]).index(w)])  # noqa: E731
    assert get(c1, "I") > 1.05 * get(c0, "I")
    assert get(c1, "II") > 1.05 * get(c0, "II")
    assert get(c1, "i") == pytest.approx(get(c0, "i"), rel=1e-6)


def test_every_key_has_a_control_grouped_with_units_and_thesis_tooltip(dash):
    for name, key in KEYS.items():
        ctl = dash.controls[name]
        assert key.source in ctl.tooltip
        if key.display_unit:
            assert f"({key.display_unit})" in _label(ctl)
    assert set(dash.cards) == {k.group for k in KEYS.values()}


def _label(ctl):
    return (ctl.slider or ctl.widget).name


def test_control_built_from_a_key_registered_later():
    """A key another module registers (e.g. ballast stiffness, log, MN/m) gets a log slider
    in display units with its thesis reference, without app changes."""
    key = Key("ballast.ky", "float", "N/m per sleeper", "ballast vertical stiffness",
              group="ballast", low=1e7, high=1e9, log=True, display_unit="MN/m",
              display_scale=1e-6, source="Table 4.1")
    seen = []
    ctl = _Control(key, 100e6, lambda k, v: seen.append((k, v)))
    assert ctl.slider.name == "ballast vertical stiffness (MN/m)"
    assert (ctl.slider.start, ctl.slider.end) == pytest.approx((1.0, 3.0))
    assert ctl.slider.value == pytest.approx(2.0)
    assert "Table 4.1" in ctl.tooltip
    ctl.slider.value = 2.5
    ctl._changed(None)
    assert seen[-1][0] == "ballast.ky" and seen[-1][1] == pytest.approx(10 ** 2.5 * 1e6)


def test_support_type_hides_controls_that_do_not_apply(dash):
    assert dash.controls["pad.ky"].panel.visible
    dash.controls["support.type"].widget.value = "free"
    assert dash.state.config["support.type"] == "free"
    assert not dash.controls["pad.ky"].panel.visible
    assert dash.controls["rail.loss_factor"].panel.visible
    assert not compute.cuton(dash.state.key)["frequency_hz"][0] > 1.0  # free rail: no cut-on


def test_curvature_straight_toggle_and_slider(dash):
    ctl = dash.controls["curvature_radius"]
    assert ctl.toggle.value and dash.state.config["curvature_radius"] == math.inf
    ctl.slider.value = math.log10(50.0)
    ctl.toggle.value = False
    assert dash.state.config["curvature_radius"] == pytest.approx(50.0)
    c_curved = compute.cuton(dash.state.key)["frequency_hz"]
    ctl.toggle.value = True
    assert dash.state.config["curvature_radius"] == math.inf
    assert not np.allclose(c_curved, compute.cuton(dash.state.key)["frequency_hz"])


def test_rail_profile_switch_changes_results_and_uses_schematic_outline(dash):
    c0 = compute.cuton(dash.state.key)["frequency_hz"]
    dash.controls["rail.profile"].widget.value = "60R1"
    assert dash.state.config["rail.profile"] == "60R1"
    assert not np.allclose(c0, compute.cuton(dash.state.key)["frequency_hz"])
    s = compute.shapes(dash.state.key, 500.0)
    assert "outline" in s["caption"] and s["y"].size == s["u"].shape[1]
    assert isinstance(dash.view_object("Wave shapes"), hv.Layout)


def test_profile_without_outline_gets_a_labelled_schematic():
    """No shipped outline: a schematic from the section's height, head and foot widths."""
    from railmodel.sections import get_section

    sec = get_section("60E1").with_(name="no-outline-profile")
    y, z, caption = compute.outline(sec)
    assert caption.startswith("schematic")
    assert np.ptp(y) == pytest.approx(sec.height, rel=1e-12)
    assert np.max(y) == pytest.approx(sec.y_foot) and np.min(y) == pytest.approx(sec.y_top)
    assert np.ptp(z) == pytest.approx(max(sec.foot_width, sec.head_width), rel=1e-12)


def test_out_of_range_typed_value_keeps_last_good_state(dash):
    before = dict(dash.state.config)
    msg = dash.state.set_typed("pad.ky=-5")
    assert msg and "pad.ky" in msg and "-5" in msg
    assert dash.state.config == before
    assert dash.typed_error.visible and "pad.ky" in dash.typed_error.object
    assert dash.state.set_typed("pad.ky=200e6") is None
    assert dash.state.config["pad.ky"] == 200e6 and not dash.typed_error.visible


def test_bad_frequency_range_message_and_recovery(dash):
    dash.fmax.value = 5.0  # below fmin = 10 Hz
    # named as the control is, not as the CLI flag (issue 13 item 7)
    assert dash.freq_error.visible and "f max" in dash.freq_error.object
    assert "--fmax" not in dash.freq_error.object
    assert dash.state.fmax == 5000.0
    dash.fmax.value = 2000.0
    assert not dash.freq_error.visible and dash.state.fmax == 2000.0


def test_measured_csv_parsing_rejects_malformed_and_oversized_files():
    ok = parse_measured_csv(b"frequency_hz,decay_db_per_m,direction\n100,3.0,vertical\n"
                            b"200,2.0,lateral\n")
    assert ok["vertical"][1][0] == 3.0 and ok["lateral"][0][0] == 200.0
    for bad in (b"a,b\n1,2\n", b"frequency_hz,decay_db_per_m\n100,abc\n",
                b"frequency_hz,decay_db_per_m\n-1,2\n", b"\xff\xfe\x00",
                b"frequency_hz,decay_db_per_m\n" + b"100,1\n" * 900_000):
        with pytest.raises(InputError):
            parse_measured_csv(bad)


def test_bad_upload_shows_message_and_session_keeps_working(dash):
    dash.tabs.active = VIEW_NAMES.index("Decay")
    dash.upload.send("bad.csv", b"not,a,decay,file\n")
    assert dash.upload_error.visible and "measured decay CSV" in dash.upload_error.object
    dash.state.set_key("pad.ky", 300e6)
    assert dash.panes["Decay"].object is not None and "Decay updated" in dash.status.object
    dash.upload.send("good.csv", b"frequency_hz,decay_db_per_m\n250,4.0\n")
    assert not dash.upload_error.visible and dash.measured["vertical"][1][0] == 4.0


def test_config_json_round_trip_loses_nothing(dash):
    st = dash.state
    st.try_update({"pad.ky": 333e6, "curvature_radius": 120.0, "pad.width": 0.12,
                   "support.y_f": None, "model.warping": False, "classical.xdb": -14.0})
    st.param.update(fmin=20.0, n=123, shape_frequency=777.0, classical=True)
    text = st.to_json()
    json.loads(text)  # standard JSON (no Infinity literals)
    other = AppState()
    assert other.load_json(text) is None
    assert other.config == st.config and other.settings() == st.settings()
    st.try_update({"curvature_radius": math.inf})
    other.load_json(st.to_json())
    assert other.config["curvature_radius"] == math.inf


def test_config_load_rejects_bad_files_and_keeps_state():
    st = AppState()
    before = dict(st.config)
    for text in ("{not json", json.dumps({"config": {"pad.ky": -1}}),
                 json.dumps({"config": {"no.such.key": 1}}),
                 json.dumps({"config": {}, "settings": {"fmin": 0}})):
        assert st.load_json(text) is not None
        assert st.config == before and "load" in st.errors


def test_url_query_round_trip():
    st = AppState()
    st.try_update({"pad.ky": 250e6, "support.location": "centroid", "curvature_radius": 80.0})
    st.param.update(per_wave=True, fmax=3000.0)
    q = st.query()
    assert q["pad.ky"] == "250000000.0" and "pad.kx" not in q
    other = AppState()
    assert other.load_query(q) is None
    assert other.config == st.config and other.settings() == st.settings()


def _cli_table(args):
    out = cli.run(args)
    return np.genfromtxt(out.splitlines(), delimiter=",", names=True, dtype=None,
                         encoding="utf-8")


def _data_lines(text: str) -> list[str]:
    """An app CSV without its two metadata comment lines (configuration, units)."""
    lines = text.splitlines()
    assert lines[0].startswith("# railmodel ") and lines[1].startswith("# units: ")
    return lines[2:]


def test_csv_export_equals_cli_numbers(dash):
    dash.state.set_key("pad.ky", 210e6)
    dash.state.set_frequencies(20.0, 3000.0, 150)
    app = np.genfromtxt(_data_lines(dash.export_csv("dispersion.csv")), delimiter=",",
                        names=True, dtype=None, encoding="utf-8")
    ref = _cli_table(["dispersion", "--set", "pad.ky=210e6", "--fmin", "20", "--fmax",
                      "3000", "--n", "150"])
    for col in ("frequency_hz", "xi_real", "xi_imag"):
        np.testing.assert_allclose(app[col], ref[col], rtol=CSV_RTOL)
    assert list(app["wave"]) == list(ref["wave"])
    app_m = "\n".join(_data_lines(dash.export_csv("mobility_cross.csv"))) + "\n"
    cli_m = cli.run(["mobility", "--set", "pad.ky=210e6", "--fmin", "20", "--fmax", "3000",
                     "--n", "150", "--force", "y@pos3", "--response", "z@pos2", "--per-wave"])
    assert app_m == cli_m


def test_plotted_mobility_is_the_exported_mobility(dash):
    """The drawn |Y| of the vertical point mobility equals 20 log10 |Y| of the CSV."""
    layout = dash.view_object("Mobility")
    curve = layout.values()[0].values()[0]
    table = np.genfromtxt(_data_lines(dash.export_csv("mobility_vertical_point.csv")),
                          delimiter=",", names=True)
    y = np.hypot(table["real"], table["imag"])
    np.testing.assert_allclose(curve.dimension_values(1), 20 * np.log10(y), rtol=1e-12)


def test_pin_reference_draws_dashed_and_lists_differences(dash):
    dash.pin.clicks += 1
    dash.state.set_key("pad.ky", 400e6)
    assert dash.state.differences() == [("pad.ky", 120e6, 400e6)]
    assert "pad.ky" in dash.diff_table.object
    for name in ("Dispersion", "Mobility", "Decay", "Wave shapes"):
        obj = dash.view_object(name)
        dashed = [el for el in obj.traverse(lambda x: x, [hv.Curve, hv.Path])
                  if el.opts.get().kwargs.get("line_dash") == "dashed"]
        assert dashed, name
    dash.unpin.clicks += 1
    assert dash.state.differences() == [] and "No reference" in dash.diff_table.object


def test_classical_overlay_and_xdb(dash):
    dash.classical.value = True
    mob = dash.view_object("Mobility")
    labels = [el.label for el in mob.values()[4]]
    assert "Timoshenko" in labels
    grid = dash._grid()
    a = compute.mobility(dash.state.key, grid, "cross (y@pos3 -> z@pos2)", "timoshenko")
    coupled = compute.mobility(dash.state.key, grid, "cross (y@pos3 -> z@pos2)")
    dash.state.set_key("classical.xdb", -20.0)
    b = compute.mobility(dash.state.key, grid, "cross (y@pos3 -> z@pos2)", "timoshenko")
    c = compute.mobility(dash.state.key, grid, "cross (y@pos3 -> z@pos2)")
    # XdB scales the classical cross mobility by 10 dB (eq. 5.6), the coupled one not at all
    np.testing.assert_allclose(np.abs(b["total"]) / np.abs(a["total"]),
                               10 ** (-10 / 20), rtol=1e-9)
    np.testing.assert_array_equal(c["total"], coupled["total"])


def test_shape_frequency_recomputes_only_the_shape_stage(dash):
    dash.tabs.active = VIEW_NAMES.index("Wave shapes")
    misses = compute._waves.cache_info().misses
    dash.shape_freq.value = math.log10(1234.0)
    dash._set_shape(None)
    assert dash.state.shape_frequency == pytest.approx(1234.0)
    assert compute._waves.cache_info().misses == misses
    assert "1234 Hz" in dash.shape_info.object
    assert "1234 Hz" in dash._current["Wave shapes"].opts.get().kwargs["title"]


def test_noise_tab_says_plainly_when_the_model_is_missing(dash):
    dash.tabs.active = VIEW_NAMES.index("Noise")
    if compute.noise_available():
        assert "Wheel model" in dash.noise_info.object
    else:
        assert "not available in this build" in dash.noise_info.object
        assert dash.panes["Noise"].object is None


class _StubNoiseResult:
    """Test double with the interface of railmodel.noise.NoiseResult (issue 4 brief);
    its numbers only exercise the view code, they are not presented as results."""

    def __init__(self):
        self.frequency = np.array([100.0, 200.0, 400.0])
        comps = ["rail", "rail_vertical", "rail_lateral", "rail_i", "rail_I", "sleeper",
                 "wheel", "total"]
        self.spl_db = {c: np.arange(3.0) + k for k, c in enumerate(comps)}
        self.power_db = dict(self.spl_db)
        self.overall_dba = {c: 50.0 + k for k, c in enumerate(comps)}
        self.wheel_model = "stub wheel"

    def table(self, kind="spl", a_weighted=False):
        src = self.spl_db if kind == "spl" else self.power_db
        return {"frequency_hz": self.frequency, **{f"{c}_db": v for c, v in src.items()}}


def test_noise_view_follows_the_rolling_noise_interface(dash, monkeypatch):
    """With a module offering rolling_noise(track, cfg) -> NoiseResult the tab shows the
    SPL spectra by component, rail power per wave, overall dB(A) and the wheel model."""
    calls = []

    class _Module:
        @staticmethod
        def rolling_noise(track, cfg):
            calls.append(cfg)
            return _StubNoiseResult()

    monkeypatch.setattr(compute, "_noise_mod", _Module)
    compute.noise.cache_clear()
    obj = dash.view_object("Noise")
    spl, power = obj.values()
    # the default wheel is the FE wheel (noise.wheel_model = fe): its natural frequencies
    # are marked above the spectra ("wheel mode (family)", app.periodic_view)
    marks = [el for el in spl if el.label.startswith("wheel mode")]
    curves = [el for el in spl if not el.label.startswith("wheel mode")]
    assert marks and dash.state.config["noise.wheel_model"] == "fe"
    assert [views.base_label(el.label) for el in curves] == ["rail", "sleeper", "wheel",
                                                             "total"]
    # the legend gives each component's overall dB(A)
    assert [el.label for el in curves][-1] == "total: 57.0 dB(A)"
    assert [views.base_label(el.label) for el in power] == ["i", "I"]
    assert "stub wheel" in dash.noise_info.object and \
        "<td>total</td><td>57.0</td>" in dash.noise_table.object
    assert calls[0] == dash.state.config
    assert "noise_spl.csv" in dash.export_table_names()
    compute.noise.cache_clear()


@pytest.mark.skipif(not __import__("os").path.exists("/usr/bin/chromedriver"),
                    reason="PNG/SVG export needs Debian chromium and chromedriver")
def test_zip_export_holds_tables_configuration_and_plots(dash):
    import io
    import zipfile

    pytest.importorskip("selenium")
    z = zipfile.ZipFile(io.BytesIO(dash.export_zip()))
    names = set(z.namelist())
    assert {"dispersion.csv", "tdr_vertical.csv", "configuration.json",
            "dispersion.png", "decay.svg", "wave_shapes.png"} <= names
    assert z.read("dispersion.png")[:8] == b"\x89PNG\r\n\x1a\n"
    assert AppState().load_json(z.read("configuration.json")) is None
    assert z.read("dispersion.csv").decode() == dash.export_csv("dispersion.csv")


@pytest.mark.parametrize("view", ["Dispersion", "Mobility", "Decay", "Wave shapes"])
def test_in_place_update_puts_the_new_data_in_the_drawn_figures(view):
    """A slider step on a drawn page writes the new data straight into the Bokeh
    sources (no redraw): the drawn sources, cut-on markers and titles must then equal
    what a fresh HoloViews render of the new state draws, and the ranges must
    cover the finite data of each figure."""
    from bokeh.document import Document
    from bokeh.models import ColumnDataSource, Range1d, Span
    import panel as pn

    doc = Document()
    pn.state.curdoc = doc
    try:
        d = Dashboard()
        doc.add_root(d.__panel__().get_root(doc))
        d.tabs.active = VIEW_NAMES.index(view)
        d.start()
        pane_model = d.panes[view]

        def drawn():
            plot = list(pane_model._plots.values())[0][0]
            models = plot.state.references()
            srcs = sorted((tuple(np.nan_to_num(np.asarray(v, float)).round(9).ravel()[:50])
                           for m in models if isinstance(m, ColumnDataSource)
                           for k, v in m.data.items() if "(" in k or k in ("xs", "ys")))
            spans = sorted(m.location for m in models if isinstance(m, Span))
            return srcs, spans, plot

        before = drawn()
        ctl = d.controls["pad.ky"]
        ctl.slider.value = math.log10(300.0)
        ctl._changed(None)
        assert d.state.config["pad.ky"] == pytest.approx(300e6)
        after = drawn()
        assert after[2] is before[2], "expected an in-place update, not a redraw"
        assert after[:2] != before[:2]
        fresh = hv.render(d.view_object(view), backend="bokeh")
        fresh_srcs = sorted((tuple(np.nan_to_num(np.asarray(v, float)).round(9).ravel()[:50])
                             for m in fresh.references() if isinstance(m, ColumnDataSource)
                             for k, v in m.data.items() if "(" in k or k in ("xs", "ys")))
        fresh_spans = sorted(m.location for m in fresh.references() if isinstance(m, Span))
        assert after[0] == fresh_srcs and after[1] == fresh_spans
        for m in after[2].state.references():
            if isinstance(m, Range1d):
                assert m.start < m.end
    finally:
        pn.state.curdoc = None


@pytest.mark.skipif(not compute.noise_available(), reason="railmodel.noise not importable")
def test_noise_controls_move_the_real_noise_view(dash):
    """With the real rolling-noise chain: the speed control raises the overall dB(A)
    (rolling noise grows with speed, Chapter 6), the contact-offset control raises the
    rail's lateral power (Section 6.4) and the tab names the wheel model in use (the
    default FE wheel: with its cross receptance the lateral power still rises with the
    offset, Table 6.6)."""
    dash.tabs.active = VIEW_NAMES.index("Noise")

    def overall():
        return compute.noise(dash.state.key).overall_dba

    n0 = overall()
    # the default wheel (issue 18): the FE wheel, its share of the dB(A) total shown
    assert "fe wheel" in dash.noise_info.object.lower()
    assert "Wheel share" in dash.noise_info.object
    assert "<td>total</td>" in dash.noise_table.object
    spl, power = dash.view_object("Noise").values()
    assert {views.base_label(el.label) for el in spl} >= {"rail", "wheel", "total"}
    assert {views.base_label(el.label) for el in power} <= set(compute.waves(dash.state.key,
                                                           dash._grid()).labels)
    dash._set_key("noise.speed", 2 * dash.state.config["noise.speed"])
    n1 = overall()
    assert n1["total"] > n0["total"] + 3.0
    dash._set_key("noise.contact_offset", 0.02)
    n2 = overall()
    assert n2["rail_lateral"] > n1["rail_lateral"] + 3.0
    assert abs(n2["rail_vertical"] - n1["rail_vertical"]) < 1.0


def test_collapsed_cards_join_the_page_when_opened(dash):
    """A collapsed card carries no controls on the page (fewer models per session);
    opening it puts exactly its applicable controls there, and they still work."""
    card = dash.cards["noise"]
    assert card.collapsed and card.visible and list(card.objects) == []
    card.collapsed = False
    names = [n for n, c in dash.controls.items() if c.key.group == "noise"
             and c.panel.visible]
    assert [id(o) for o in card.objects] == [id(dash.controls[n].panel) for n in names]
    before = dash.state.config["noise.speed"]
    ctl = dash.controls["noise.speed"]
    ctl.slider.value = ctl.slider.value + 10 * ctl.slider.step
    ctl._changed(None)
    assert dash.state.config["noise.speed"] > before
    card.collapsed = True
    assert list(card.objects) == []


def test_first_page_builds_only_what_it_shows(dash):
    """A session's first page carries the open cards' controls and the first view, not the
    collapsed cards' controls, the other tabs' contents (each joins when first shown):
    fewer models to build on the server's event loop, to send and to draw (issue 13/16)."""
    built = {n for n, _ in dash.controls.built()}
    open_groups = {g for g, c in dash.cards.items() if not c.collapsed}
    assert built and all(KEYS[n].group in open_groups for n in built)
    assert "damper.mass" not in built and "noise.speed" not in built
    titles = dash.tabs._names
    shown = {}
    for title in ("Mobility", "Noise", "Fit", "Study", "Help"):
        holder = dash.tabs.objects[titles.index(title)]
        assert list(holder.objects) == []
        dash.tabs.active = titles.index(title)
        assert len(holder.objects) == 1
        shown[title] = holder.objects[0]
    dash.tabs.active = titles.index("Fit")  # shown again: the same content, not rebuilt
    assert dash.tabs.objects[titles.index("Fit")].objects == [shown["Fit"]]
    # a control built late shows the state's value and its error
    dash.state.set_key("noise.speed", 1e9)
    ctl = dash.controls["noise.speed"]
    assert ctl.error.visible and "noise.speed" in ctl.error.object
    assert ctl.get() == pytest.approx(dash.state.config["noise.speed"])


def test_law_constants_show_only_when_their_law_applies(dash):
    """The Zener constants appear with a Zener pad, the WLF constants with a WLF shift of a
    frequency-dependent pad, the power-law reference preload with a power law; the
    temperature and preload sliders stay, with a note while their law makes them inert."""
    def shown():
        return {n for n in dash._card_keys["pads"]
                if dash.controls[n].panel in dash.cards["pads"].objects}

    assert {"pad.zener_ratio", "pad.wlf_c1", "pad.activation_energy",
            "pad.preload_ref"}.isdisjoint(shown())
    assert {"pad.temperature", "pad.preload", "pad.frequency_law"} <= shown()
    assert "no effect" in dash.controls["pad.temperature"].note.object
    assert "no effect" in dash.controls["pad.preload"].note.object
    dash._set_key("pad.frequency_law", "zener")
    s = shown()
    assert {"pad.zener_ratio", "pad.zener_alpha", "pad.zener_frequency", "pad.wlf_c1",
            "pad.wlf_c2", "pad.temperature_law"} <= s and "pad.activation_energy" not in s
    assert not dash.controls["pad.temperature"].note.visible
    dash._set_key("pad.temperature_law", "arrhenius")
    s = shown()
    assert "pad.activation_energy" in s and "pad.wlf_c1" not in s
    dash.state.set_typed("pad.preload_law=power:1.5")
    assert "pad.preload_ref" in shown() and not dash.controls["pad.preload"].note.visible
    # the solver reads the hidden keys regardless: the relevance is the dashboard's only
    assert KEYS["pad.zener_ratio"].relevant(lambda k: "zener" if k == "pad.frequency_law"
                                            else None)
    assert not KEYS["pad.wlf_c1"].relevant({"pad.frequency_law": "constant"}.get)
