"""Issue 13: the Dispersion view's cut-on table on periodic track, the continuous
equivalent's cut-ons beside the stop bands (Python objects, no browser)."""

import re

import numpy as np
import pytest

from railmodel import cli
from railmodel.app import compute, compute_extra
from railmodel.app.main import VIEW_NAMES

#: the table prints 4 significant digits (``:.4g``): a value read back is within half
#: a unit of the 4th digit
PRINT_RTOL = 5e-4


@pytest.fixture
def dash(dash):
    """The conftest's started dashboard with the Dispersion tab shown."""
    dash.tabs.active = VIEW_NAMES.index("Dispersion")
    return dash


def rows(html):
    """{row header: [(name, frequencies...)]} of the periodic cut-on table."""
    out = {}
    for head, cell in re.findall(r"<tr><th>(.*?)</th><td>(.*?)</td></tr>", html):
        out[head] = [(name, [float(x) for x in re.findall(r"[\d.]+(?:e[+-]\d+)?",
                                                         re.sub(r"kd=\S+", "", rest))])
                     for name, rest in re.findall(r"<b>(.*?)</b> ([^<]*)", cell)]
    return out


SMEARED = "cut-on, continuous equivalent (supports smeared per metre)"
BLOCH = "cut-on on the periodic supports (first pass band opens, 20 Hz – 5 kHz)"
BANDS = "stop bands, periodic supports (undamped track)"
PP = "pinned-pinned"


def test_periodic_table_shows_the_continuous_cutons_beside_the_stop_bands(dash):
    continuous = compute.cuton(dash.state.key)
    dash.controls["support.layout"].widget.value = "periodic"
    html = dash.cuton_info.object
    assert "rm-cuton-periodic" in html
    got = rows(html)
    assert list(got) == [SMEARED, BLOCH, BANDS, PP]
    # the continuous equivalent: the same configuration's cut-ons on continuous supports
    want = sorted(zip(continuous["frequency_hz"], continuous["wave"]))
    assert [n for n, _ in got[SMEARED]] == [str(w) for _, w in want]
    np.testing.assert_allclose([f[0] for _, f in got[SMEARED]], [f for f, _ in want],
                               rtol=PRINT_RTOL)
    # the stop bands and pinned-pinned frequencies of the band analysis, every one
    b = compute_extra.bands(dash.state.key)
    stops = sorted(b.stop_bands, key=lambda s: s.lower)
    assert [n for n, _ in got[BANDS]] == [f"{s.group} kd={'π' if s.kd == 'pi' else s.kd}"
                                          for s in stops]
    np.testing.assert_allclose([f for _, f in got[BANDS]], [[s.lower, s.upper]
                                                           for s in stops], rtol=PRINT_RTOL)
    assert dict((n, f[0]) for n, f in got[PP]) == pytest.approx(b.pinned_pinned,
                                                               rel=PRINT_RTOL)
    # the Bloch waves' own cut-ons: each wave's lowest band edge, an opening one
    first = {}
    for e in sorted(b.edges, key=lambda e: e.frequency):
        first.setdefault(e.wave, e)
    assert got[BLOCH] and all(first[n].opening for n, _ in got[BLOCH])
    np.testing.assert_allclose([f[0] for _, f in got[BLOCH]],
                               [first[n].frequency for n, _ in got[BLOCH]], rtol=PRINT_RTOL)


def test_the_continuous_equivalent_row_is_the_cli_cuton_of_periodic_track(dash, capsys):
    """railmodel cuton on periodic track lists the smeared track's cut-ons, then the
    band rows: the table's first row is the first part."""
    dash.controls["support.layout"].widget.value = "periodic"
    assert cli.main(["cuton", "--set", "support.layout=periodic"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()[1:]
    waves = [(float(r.split(",")[0]), r.split(",")[1]) for r in lines
             if not r.split(",")[1].startswith(("pinned-pinned", "stop-band"))]
    got = rows(dash.cuton_info.object)[SMEARED]
    assert [n for n, _ in got] == [w for _, w in sorted(waves)]


def test_table_follows_the_support_layout_both_ways(dash):
    """Periodic replaces the continuous table (it was left as it was before), and back."""
    before = dash.cuton_info.object
    assert "rm-cuton-periodic" not in before and "<th>cut-on</th>" in before
    dash.controls["support.layout"].widget.value = "periodic"
    assert "rm-cuton-periodic" in dash.cuton_info.object
    dash.controls["support.layout"].widget.value = "continuous"
    assert dash.cuton_info.object == before
