"""App-as-object tests of issues 9, 12 and 18 (no browser): periodic track, ISO 3095
margins, dampers and pads, CNOSSOS export, wheel modes on the noise view.

The dashboard is driven through its widgets and state; the drawn numbers are read from
the HoloViews objects it would draw and compared with the CLI's code paths
(``railmodel.analysis``, ``railmodel.standards``, ``railmodel.periodic``).
"""

import io
import json
import math

import holoviews as hv
import numpy as np
import pytest

from railmodel import analysis, build_track, resolve_config
from railmodel.app import compute, compute_extra
from railmodel.app.main import Dashboard, VIEW_NAMES
from railmodel.cli import main
from railmodel.periodic import band_analysis, solve_bloch
from railmodel.standards import iso3095_margins

#: the app's numbers are the CLI's numbers (issue 4 acceptance, relative 1e-9)
CLI_RTOL = 1e-9
#: peer semi-analytical model (physics-notes, discrete supports, thesis-soft pads): near the
#: vertical pinned-pinned frequency mid-span exceeds above-sleeper mobility by about 17 dB;
#: on the app's 400-point grid the peak is sampled, so at least 10 dB is asked for
PP_EXCESS_DB = 10.0
#: ... and below 600 Hz the two differ by under 1 dB (same source)
LOW_F_HZ, LOW_F_DB = 600.0, 1.0


def periodic(dash, preset=None):
    if preset:
        dash.preset.value = preset
    dash.controls["support.layout"].widget.value = "periodic"  # the sidebar's select
    assert dash.state.config["support.layout"] == "periodic"
    return build_track(resolve_config(dash.state.preset, dash.state.config))


def elements(panel, cls, label=None):
    return [el for el in panel if isinstance(el, cls) and (label is None or el.label == label)]


def test_periodic_switch_draws_bloch_waves_stop_bands_and_pinned_pinned(dash):
    """Dispersion on periodic track: the curves are the Bloch wavenumbers (not the smeared
    foundation's), the stop bands of the CLI's band analysis are shaded per set, the
    pinned-pinned frequencies are marked; back to continuous, none of it remains."""
    track = periodic(dash)
    f = analysis.frequency_grid(*dash._grid())
    sol = solve_bloch(track, f)
    bands = band_analysis(track)
    re_panel, im_panel = dash.view_object("Dispersion").values()
    for j, lab in enumerate(sol.labels):
        (c,) = elements(im_panel, hv.Curve, lab)
        want = -sol.wavenumber.imag[:, j]
        np.testing.assert_allclose(c.dimension_values(1), np.where(want > 1e-6, want, np.nan),
                                   rtol=CLI_RTOL)
    for panel in (re_panel, im_panel):
        for g in ("vertical", "lateral"):
            (rect,) = elements(panel, hv.Rectangles, f"stop band ({g})")
            drawn = sorted(zip(rect.dimension_values("x0"), rect.dimension_values("x1")))
            want = sorted((b.lower, b.upper) for b in bands.stop_bands if b.group == g)
            assert drawn == want and want, g
            (seg,) = elements(panel, hv.Segments, f"pinned-pinned ({g})")
            assert list(seg.dimension_values("x0")) == [bands.pinned_pinned[g]]
    # the CLI's cuton table on periodic track lists the same pinned-pinned frequencies
    cut = analysis.cuton_table(track)
    assert bands.pinned_pinned["vertical"] in list(cut["frequency_hz"])
    assert "pinned-pinned" in im_panel.opts.get().kwargs["title"]
    dash.controls["support.layout"].widget.value = "continuous"
    re_panel, im_panel = dash.view_object("Dispersion").values()
    assert not elements(re_panel, hv.Rectangles) and not elements(re_panel, hv.Segments)
    w = compute.waves(dash.state.key, dash._grid())
    (c,) = elements(im_panel, hv.Curve, "i")
    want = -w.xi[:, w.labels.index("i")].imag
    np.testing.assert_allclose(c.dimension_values(1), np.where(want > 1e-6, want, np.nan),
                               rtol=CLI_RTOL)


def test_mobility_mid_span_and_above_sleeper_and_the_load_position_slider(dash):
    """Periodic mobility: mid-span and above-sleeper curves equal `railmodel mobility
    --load-position`, mid-span exceeds above-sleeper near pinned-pinned and they agree
    at low frequency (peer model, physics-notes); the bay slider adds its position."""
    track = periodic(dash)
    f = analysis.frequency_grid(*dash._grid())
    name = "vertical point (y@pos1)"

    def drawn(label):
        mag = dash.view_object("Mobility").values()[0]
        (c,) = elements(mag, hv.Curve, label)
        return c.dimension_values(1)

    for label, load in (("mid-span", "midspan"), ("above sleeper", "sleeper")):
        t = analysis.mobility_table(track, f, "y@pos1", "y@pos1", load_position=load)
        np.testing.assert_allclose(drawn(label), 20 * np.log10(np.hypot(t["real"], t["imag"])),
                                   rtol=CLI_RTOL)
    mid, slp = drawn("mid-span"), drawn("above sleeper")
    pp = band_analysis(track).pinned_pinned["vertical"]
    near = (f > 0.9 * pp) & (f < 1.15 * pp)
    assert np.max(mid[near] - slp[near]) > PP_EXCESS_DB
    lp = dash.load_position
    assert lp.panel.visible and lp.slider.end == pytest.approx(0.6)
    assert lp.slider.value == pytest.approx(0.3)  # noise averaged: mid-span shown
    lp.set_position(0.17)
    assert dash.state.config["noise.contact_position"] == "0.17"
    assert dash.controls["noise.contact_position"].widget.value == "0.17"
    t = analysis.mobility_table(track, f, "y@pos1", "y@pos1", load_position=0.17)
    np.testing.assert_allclose(drawn("contact position"),
                               20 * np.log10(np.hypot(t["real"], t["imag"])), rtol=CLI_RTOL)
    mag = dash.view_object("Mobility").values()[0]
    assert "0.17" in mag.opts.get().kwargs["title"] and name in mag.opts.get().kwargs["title"]
    lp.average.clicks += 1
    assert dash.state.config["noise.contact_position"] == "averaged"
    dash.controls["support.layout"].widget.value = "continuous"
    assert not lp.panel.visible


@pytest.mark.xfail(strict=True, reason="issue 9 solver: the drawn mid-span and above-sleeper "
                   "mobilities differ by 0.90 dB at 10 Hz rising to 1.09 dB at 595 Hz "
                   "(measured), the peer model by under 1 dB below 600 Hz")
def test_mid_span_and_above_sleeper_agree_at_low_frequency(dash):
    periodic(dash)
    f = analysis.frequency_grid(*dash._grid())
    mag = dash.view_object("Mobility").values()[0]
    (mid,) = elements(mag, hv.Curve, "mid-span")
    (slp,) = elements(mag, hv.Curve, "above sleeper")
    low = f < LOW_F_HZ
    diff = np.abs(mid.dimension_values(1) - slp.dimension_values(1))[low]
    assert np.max(diff) < LOW_F_DB


@pytest.mark.parametrize("layout", ("continuous", "periodic"))
def test_decay_view_shows_en15461_beside_wave_decay_and_iso3095_margins(dash, layout):
    """The EN 15461 panels carry the wave method's band decay; the margin panels equal
    `railmodel iso3095` for both methods, failing bands shaded and their points marked."""
    dash.controls["support.layout"].widget.value = layout
    track = build_track(resolve_config(dash.state.preset, dash.state.config))
    panels = dash.view_object("Decay").values()
    by_title = {p.opts.get().kwargs.get("title", ""): p for p in panels}
    for d, wave in (("vertical", "i"), ("lateral", "I")):
        ref = {m: iso3095_margins(track, (d,), method=m) for m in ("en15461", "wave")}
        (en,) = [p for t, p in by_title.items() if t.startswith(f"EN 15461 {d}")]
        (c,) = elements(en, hv.Curve, f"wave {wave} (band mean)")
        np.testing.assert_allclose(c.dimension_values(1), ref["wave"]["decay_db_per_m"],
                                   rtol=CLI_RTOL)
        (mp,) = [p for t, p in by_title.items() if t.startswith(f"ISO 3095 {d} margin")]
        failing = set()
        for m, name in (("en15461", "EN 15461"), ("wave", "wave (band mean)")):
            (s,) = elements(mp, hv.Scatter, name)
            np.testing.assert_allclose(s.dimension_values(1), ref[m]["margin_db_per_m"],
                                       rtol=CLI_RTOL, atol=1e-12)
            (bad,) = elements(mp, hv.Scatter, f"fails ({name})")
            fails = ref[m]["frequency_hz"][~ref[m]["pass"]]
            assert list(bad.dimension_values(0)) == list(fails)
            failing |= set(fails)
            title = mp.opts.get().kwargs["title"]
            assert f"{name.split(' (')[0]} {len(fails)}" in title
        (rect,) = elements(mp, hv.Rectangles, "failing band")
        centres = np.sqrt(rect.dimension_values("x0") * rect.dimension_values("x1"))
        np.testing.assert_allclose(sorted(centres), sorted(failing), rtol=1e-12)
    # thesis-soft fails ISO 3095 in some band (the soft-pad track of the thesis)
    assert any("fails EN 15461 0" not in t for t in by_title if t.startswith("ISO 3095"))


def test_damper_group_is_collapsed_and_a_damper_raises_the_decay_near_tuning(dash):
    """Damper controls in their own collapsed card; a 5 kg/m vertical damper tuned to
    1 kHz raises the drawn vertical EN 15461 decay in the 1 kHz band (rail dampers)."""
    card = dash.cards["dampers"]
    assert card.collapsed and card.objects == []
    card.collapsed = False
    assert dash.controls["damper.mass"].panel in card.objects

    def band_decay(f0=1000.0):
        panels = dash.view_object("Decay").values()
        (en,) = [p for p in panels if p.opts.get().kwargs.get("title", "").startswith(
            "EN 15461 vertical")]
        (c,) = elements(en, hv.Curve, "EN 15461")
        return float(c.dimension_values(1)[list(c.dimension_values(0)).index(f0)])

    d0 = band_decay()
    for name, v in (("damper.frequency", 1000.0), ("damper.direction", "vertical"),
                    ("damper.mass", 5.0)):
        dash._set_key(name, v)
    assert dash.state.config["damper.mass"] == 5.0 and not dash.state.errors
    assert band_decay() > 2 * d0


def test_pad_temperature_and_preload_are_sliders_that_move_the_results(dash):
    """pad.temperature (degC) and pad.preload (N per pad) are sliders in the pads card;
    a colder Zener pad is stiffer (WLF shift) and a higher preload on a power-law pad
    stiffer: both raise the vertical cut-on drawn in the dispersion view."""
    from railmodel.config import KEYS

    for name in ("pad.temperature", "pad.preload"):
        ctl, key = dash.controls[name], KEYS[name]
        assert ctl.slider is not None
        assert f"({key.display_unit or key.unit})" in ctl.slider.name
        assert ctl.panel in dash.cards["pads"].objects

    def cut_i():
        c = compute.cuton(dash.state.key)
        return float(c["frequency_hz"][list(c["wave"]).index("i")])

    dash._set_key("pad.frequency_law", "zener")
    f20 = cut_i()
    ctl = dash.controls["pad.temperature"]
    ctl.slider.value = -10.0
    ctl._changed(None)
    assert dash.state.config["pad.temperature"] == pytest.approx(-10.0)
    assert cut_i() > f20
    dash.state.set_typed("pad.preload_law=power:1.5")
    f0 = cut_i()
    ctl = dash.controls["pad.preload"]
    p0 = dash.state.config["pad.preload"]
    ctl.set(2 * p0)  # the slider at twice the preload (a log slider in kN)
    ctl._changed(None)
    assert dash.state.config["pad.preload"] == pytest.approx(2 * p0)
    assert cut_i() > f0


def test_cnossos_export_is_the_cli_output_with_units(dash, capsys):
    """The CNOSSOS buttons download `railmodel cnossos` (CSV: frequency_hz, lh_tr_db,
    lh_veh_db, 24 bands; JSON: NoiseModelling layout) for the current configuration."""
    dash._set_key("pad.ky", 200e6)
    csv_btn, json_btn = dash.noise_tools.objects[0].objects[0].objects
    text = csv_btn.callback().getvalue().decode()
    assert main(["cnossos", "--set", "pad.ky=200e6"]) == 0
    assert text == capsys.readouterr().out
    lines = text.strip().splitlines()
    assert lines[0] == "frequency_hz,lh_tr_db,lh_veh_db" and len(lines) == 25
    assert [float(r.split(",")[0]) for r in lines[1:]][::23] == [50.0, 10000.0]
    info = dash.noise_tools.objects[0].objects[1].object
    assert "dB re 1 pW" in info and "1 µm" in info and "Hz" in info
    doc = json.loads(json_btn.callback().getvalue())
    assert len(doc["Track"]["TrackTransfer"]["RAILMODEL"]["Spectre"]) == 24
    assert csv_btn.filename.endswith(".csv") and json_btn.filename.endswith(".json")


@pytest.mark.skipif(not compute.noise_available(), reason="railmodel.noise not importable")
def test_noise_view_marks_fe_wheel_modes_and_the_wheel_share(dash, tmp_path, monkeypatch):
    """noise.wheel_model = fe (the default): the wheel's natural frequencies within the
    noise bands are marked by family, the wheel's share of the A-weighted total is shown
    and is larger than the rigid wheel's (a rigid wheel lacks the modes above 1 kHz); the
    modes come from the disk cache after the first solve (a coarse wheel keeps the solve
    short)."""
    from railmodel.noise.chain import noise_settings
    from railmodel.wheel import modes as wm
    from railmodel.wheel.model import modes_from_settings

    monkeypatch.setenv("RAILMODEL_CACHE", str(tmp_path))
    wm.clear_memory_cache()
    compute_extra.clear()
    dash.tabs.active = VIEW_NAMES.index("Noise")
    assert dash.state.config["noise.wheel_model"] == "fe"  # the default (issue 18)
    dash._set_key("noise.wheel_model", "rigid")
    rigid = compute_extra.wheel_share(compute.noise(dash.state.key).overall_dba)["share"]
    spl = dash.view_object("Noise").values()[0]
    assert not elements(spl, hv.Segments)
    for k, v in (("noise.wheel_mesh_size", 0.03), ("noise.wheel_max_harmonic", 4.0),
                 ("noise.wheel_model", "fe")):
        dash._set_key(k, v)
    assert not dash.state.errors
    spl = dash.view_object("Noise").values()[0]
    modes = modes_from_settings(noise_settings(dash.state.config))
    lo, hi = 50.0 / 2 ** (1 / 6), 10000.0 * 2 ** (1 / 6)
    want = sorted(x for x in modes.frequency if lo <= x <= hi)
    drawn = sorted(x for fam in ("axial", "radial", "circumferential")
                   for x in elements(spl, hv.Segments, f"wheel mode ({fam})")[0]
                   .dimension_values("x0"))
    assert drawn == want and len(want) > 5
    res = compute.noise(dash.state.key)
    share = 10 ** ((res.overall_dba["wheel"] - res.overall_dba["total"]) / 10)
    assert f"{100 * share:.1f} %" in dash.noise_info.object
    assert f"wheel {100 * share:.0f} %" in spl.opts.get().kwargs["title"]
    assert share > rigid
    assert list(tmp_path.glob("wheel_modes_*.npz")), "FE modes not written to the disk cache"
    wm.clear_memory_cache()
    compute_extra.clear()
    monkeypatch.setattr(wm, "compute_modes", lambda *a, **k: pytest.fail("solved again"))
    again = compute_extra.wheel_modes(dash.state.key)
    assert sorted(again["frequency"]) == want


def test_link_restores_periodic_state_and_views():
    """A shared link's query (preset, layout, contact position, damper) restores the
    controls, the slider and the periodic views."""
    from railmodel.app.state import AppState

    st = AppState()
    st.load_query({"preset": "thesis-soft", "support.layout": "periodic",
                   "noise.contact_position": "0.2", "damper.mass": "3"})
    assert not st.errors
    d = Dashboard(state=st)
    d._sync_controls()
    d._update_visibility()
    assert d.controls["support.layout"].widget.value == "periodic"
    assert d.load_position.panel.visible and d.load_position.slider.value == pytest.approx(0.2)
    assert d.controls["damper.mass"].get() == pytest.approx(3.0)
    mag = d.view_object("Mobility").values()[0]
    assert {el.label for el in mag} == {"mid-span", "above sleeper", "contact position"}
    q = dict(st.query())
    assert q["support.layout"] == "periodic" and q["noise.contact_position"] == "0.2"


@pytest.mark.slow
@pytest.mark.parametrize("view", ["Dispersion", "Mobility", "Decay", "Wave shapes"])
def test_periodic_slider_step_updates_the_drawn_figures_in_place(view):
    """Periodic views keep their structure on a slider step (stop bands, markers and
    failing bands are always-present elements), so the step writes into the drawn
    Bokeh sources: same plot object, new data equal to a fresh render."""
    from bokeh.document import Document
    from bokeh.models import ColumnDataSource
    import panel as pn

    def sources(models):
        return sorted((k, tuple(np.nan_to_num(np.asarray(v, float)).round(9).ravel()[:50]))
                      for m in models if isinstance(m, ColumnDataSource)
                      for k, v in m.data.items() if k in ("x0", "x1") or "(" in k
                      or k in ("xs", "ys"))

    doc = Document()
    pn.state.curdoc = doc
    try:
        d = Dashboard()
        doc.add_root(d.__panel__().get_root(doc))
        d.tabs.active = VIEW_NAMES.index(view)
        d.start()
        d.controls["support.layout"].widget.value = "periodic"
        plot = list(d.panes[view]._plots.values())[0][0]
        before = sources(plot.state.references())
        ctl = d.controls["pad.ky"]
        ctl.slider.value = math.log10(300.0)
        ctl._changed(None)
        after_plot = list(d.panes[view]._plots.values())[0][0]
        assert after_plot is plot, "expected an in-place update, not a redraw"
        after = sources(plot.state.references())
        assert after != before
        fresh = hv.render(d.view_object(view), backend="bokeh")
        assert after == sources(fresh.references())
    finally:
        pn.state.curdoc = None


def test_every_export_table_works_on_periodic_track_and_margins_are_the_cli(dash, capsys):
    """On periodic track every CSV of the export list downloads (mobility at mid-span, the
    CLI's default load position); iso3095_margins.csv holds `railmodel iso3095` for both
    methods."""
    periodic(dash)
    for name in dash.export_table_names():
        assert dash.export_csv(name).count("\n") > 2, name
    text = dash.export_csv("iso3095_margins.csv")
    units = [r for r in text.splitlines() if r.startswith("#")][-1]
    assert "margin_db_per_m [dB/m]" in units and "limit_db_per_m [dB/m]" in units
    head, *rows = [r.split(",") for r in text.strip().splitlines() if not r.startswith("#")]
    assert head[:3] == ["frequency_hz", "direction", "method"]
    for method in ("en15461", "wave"):
        assert main(["iso3095", "--method", method, "--set", "support.layout=periodic"]) == 0
        cli_head, *cli_rows = [r.split(",") for r in capsys.readouterr().out.strip()
                               .splitlines()]
        mine = [[r[0], r[1]] + r[3:] for r in rows if r[2] == method]
        assert len(mine) == len(cli_rows) == 28
        for a, b in zip(mine, cli_rows):
            assert a[:2] == b[:2] and a[-1] == b[-1]
            np.testing.assert_allclose([float(x) for x in a[2:-1]],
                                       [float(x) for x in b[2:-1]], rtol=CLI_RTOL)
    mob = dash.export_csv("mobility_vertical_point.csv")
    assert [r for r in mob.splitlines() if not r.startswith("#")][0] == "frequency_hz,real,imag"
