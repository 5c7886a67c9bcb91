"""Issue 13: the CSV export of the Mobility view's chosen points and quantity
(``mobility_view.csv``), as Python objects (no browser)."""

import io
import re
import zipfile

import numpy as np
import pytest

from railmodel import analysis
from railmodel.app import compute, export, points, views, viewtools
from railmodel.app.main import VIEW_NAMES
from railmodel.config import build_track, resolve_config

NAME = export.MOBILITY_VIEW_CSV
#: the CSV's 17 significant digits and the CLI's code path: equal to rounding
CSV_RTOL = 1e-12
#: the wave superposition of the solver: the per-wave parts sum to the total to rounding
#: (the same residue sum, reordered)
SUM_RTOL = 1e-9


@pytest.fixture
def dash(dash):
    """The conftest's started dashboard with the Mobility tab shown."""
    dash.tabs.active = VIEW_NAMES.index("Mobility")
    return dash


def read(text):
    """(metadata line, {column: unit}, structured array) of an app CSV."""
    lines = text.splitlines()
    assert lines[0].startswith("# railmodel ") and lines[1].startswith("# units: ")
    units = dict(re.findall(r"(\S+) \[((?:[^\[\]]|\[[^\]]*\])+)\]", lines[1][len("# units: "):]))
    cols = lines[2].split(",")
    data = np.genfromtxt(lines[3:], delimiter=",")
    return lines[0], units, cols, {c: data[:, i] for i, c in enumerate(cols)}


def choose(dash, specs, quantity):
    dash.mobility_tools.points.value = list(specs)
    dash.mobility_tools.quantity.value = quantity
    assert dash.state.points == points.join(specs) and dash.state.quantity == quantity


def test_chosen_points_and_quantity_exported_with_units_and_configuration(dash):
    """The chosen points in the chosen quantity: the numbers of the CLI's mobility table
    (the contact point at a 10 mm offset is pos3, Fig. 5.1), headers with units, the
    configuration and what the view shows in the metadata line."""
    dash.state.set_key("noise.contact_offset", 0.010)
    choose(dash, ["y@contact", "y@pos1>y@foot"], "accelerance")
    meta, units, cols, t = read(dash.export_csv(NAME))
    assert cols == ["frequency_hz"] + [f"{p}_{s}" for s in ("y@contact", "y@pos1>y@foot")
                                       for p in ("real", "imag", "db", "phase_deg")]
    assert list(units) == cols
    assert units["real_y@contact"] == units["imag_y@pos1>y@foot"] == "m/(s^2 N)"
    assert units["db_y@contact"] == points.QUANTITIES["accelerance"][1]
    assert units["phase_deg_y@contact"] == "deg" and units["frequency_hz"] == "Hz"
    assert "view: mobility view, accelerance (m/(s^2 N))" in meta
    assert "y@contact at y = " in meta and "z = 10 mm" in meta
    assert "noise.contact_offset=0.01;" in meta and "preset thesis-soft" in meta
    tr = build_track(resolve_config("thesis-soft", dash.state.config))
    f = analysis.frequency_grid(*dash._grid())
    for col, (fp, rp) in (("y@contact", ("y@pos3", "y@pos3")),
                          ("y@pos1>y@foot", ("y@pos1", "y@foot"))):
        cli = analysis.mobility_table(tr, f, fp, rp, kind="accelerance")
        np.testing.assert_allclose(t["frequency_hz"], cli["frequency_hz"], rtol=CSV_RTOL)
        np.testing.assert_allclose(t[f"real_{col}"], cli["real"], rtol=CSV_RTOL)
        np.testing.assert_allclose(t[f"imag_{col}"], cli["imag"], rtol=CSV_RTOL)


def test_exported_levels_are_the_plotted_curves(dash):
    choose(dash, ["z@contact", "y@pos3>z@pos2"], "receptance")
    _, _, _, t = read(dash.export_csv(NAME))
    panels = dash.view_object("Mobility").values()
    for i, spec in enumerate(("z@contact", "y@pos3>z@pos2")):
        mag, phase = panels[2 * i].values()[0], panels[2 * i + 1].values()[0]
        assert mag.label == "coupled"
        np.testing.assert_allclose(t[f"db_{spec}"], mag.dimension_values(1), rtol=CSV_RTOL)
        np.testing.assert_allclose(t[f"phase_deg_{spec}"], phase.dimension_values(1),
                                   rtol=CSV_RTOL, atol=1e-9)
        np.testing.assert_allclose(
            t[f"db_{spec}"], views.db(t[f"real_{spec}"] + 1j * t[f"imag_{spec}"]),
            rtol=CSV_RTOL)


def test_contact_offset_moves_the_exported_contact_mobility_only(dash):
    choose(dash, ["y@contact", "y@pos1"], "mobility")
    _, _, _, before = read(dash.export_csv(NAME))
    dash.state.set_key("noise.contact_offset", 0.015)
    meta, _, _, after = read(dash.export_csv(NAME))
    assert "z = 15 mm" in meta
    assert np.max(np.abs(after["db_y@contact"] - before["db_y@contact"])) > 0.1  # dB
    np.testing.assert_array_equal(after["real_y@pos1"], before["real_y@pos1"])


def test_per_wave_and_classical_columns_when_the_view_shows_them(dash):
    choose(dash, ["y@pos1"], "mobility")
    dash.per_wave.value = True
    dash.classical.value = True
    meta, units, cols, t = read(dash.export_csv(NAME))
    assert "with per-wave parts and classical Timoshenko" in meta
    waves = [c[len("real_y@pos1_"):] for c in cols
             if c.startswith("real_y@pos1_") and c != "real_y@pos1_timoshenko"]
    assert waves == list(compute.mobility(dash.state.key, dash._grid(), "y@pos1")["per_wave"])
    assert units["real_y@pos1_i"] == "m/(s N) (one wave's part)"
    total = t["real_y@pos1"] + 1j * t["imag_y@pos1"]
    parts = sum(t[f"real_y@pos1_{w}"] + 1j * t[f"imag_y@pos1_{w}"] for w in waves)
    np.testing.assert_allclose(parts, total, rtol=SUM_RTOL)
    classical = compute.mobility(dash.state.key, dash._grid(), "y@pos1", "timoshenko")
    np.testing.assert_allclose(t["real_y@pos1_timoshenko"], classical["total"].real,
                               rtol=CSV_RTOL)
    dash.per_wave.value = dash.classical.value = False
    assert read(dash.export_csv(NAME))[2] == ["frequency_hz", "real_y@pos1", "imag_y@pos1",
                                              "db_y@pos1", "phase_deg_y@pos1"]


def test_in_the_selector_and_the_zip(dash):
    choose(dash, ["z@contact"], "receptance")
    assert NAME in dash.export_table_names()
    dash.table_select.value = NAME
    z = zipfile.ZipFile(io.BytesIO(dash._zip_files(
        dash._snapshot(phase=0.0), dash.state.shape_frequency, dash.state.to_json(),
        dash._zip_meta())))
    assert z.read(NAME).decode() == dash.export_csv(NAME)


def test_periodic_track_exports_the_load_positions_the_view_draws(dash):
    dash.controls["support.layout"].widget.value = "periodic"
    meta, units, cols, t = read(dash.export_csv(NAME))
    assert "periodic track" in meta and "chosen points apply on continuous track" in meta
    assert "real_y@pos1@mid-span" in cols and "real_y@pos3>z@pos2@above_sleeper" in cols
    assert units["real_y@pos1@mid-span"] == "m/(s N)"
    from railmodel.app import compute_extra

    r = compute_extra.periodic_mobility(dash.state.key, dash._grid(),
                                        "vertical point (y@pos1)")
    np.testing.assert_allclose(t["real_y@pos1@mid-span"], r["curves"]["mid-span"].real,
                               rtol=CSV_RTOL)


def test_another_quantity_is_drawn_on_its_own_axis_range(drawn):
    """Mobility -> receptance in a drawn session: the magnitude axis follows the new
    quantity (it kept the mobility's range, the receptance curves were off the axis)."""
    _, d = drawn("Mobility")
    for q in ("receptance", "accelerance", "mobility"):
        d.mobility_tools.quantity.value = q
        assert d.active_view not in d._stale
        ranges = viewtools.figure_ranges(d.panes["Mobility"])
        for i, spec in enumerate(points.split(d.state.points)):
            level = views.db(compute.mobility(d.state.key, d._grid(), spec, "coupled",
                                              q)["total"])
            y0, y1 = ranges[2 * i][2:]
            assert y0 <= level.min() and level.max() <= y1, (q, spec, (y0, y1))
