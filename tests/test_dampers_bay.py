"""Rail dampers one per bay on periodic track and tuned by stiffness (issue 12).

Tolerances:
* RECIPROCITY_TOL = 1e-9 (relative): the bound of tests/test_periodic.py (round-off of
  the 2n x 2n solves of the exact periodic response);
* PASSIVE_TOL = 1e-9 (relative to the largest eigenvalue): round-off of eigvalsh, as
  tests/test_dampers.py;
* LIMIT_RTOL = 0.01: n point absorbers of mass m d / n at supports spaced d / n against
  the same mass per metre spread continuously on the same supports (d / n = 0.075 m,
  n = 8). Lumping a distributed load into points at spacing h is the midpoint rule of the
  wave field: relative error about (k h)^2 / 12, 2e-3 for the lateral bending wavenumber
  k ~ 15 rad/m of 60E1 at 5 kHz (k = (w^2 m / EI_z)^(1/4)); the test also asks the error
  to fall (at least 2x per halving of h: second order gives 4x);
* TUNING_RTOL = 1e-6 (railmodel.dampers): damper.stiffness k = m (2 pi f)^2 and
  damper.frequency f are the same damper.
"""

from dataclasses import replace

import numpy as np
import pytest

from railmodel import build_track, parse_point, resolve_config
from railmodel.cli import main
from railmodel.dampers import TUNING_RTOL, RailDamper, TunedMass
from railmodel.errors import InputError
from railmodel.periodic import PeriodicSupport, periodic_receptance, solve_bloch

RECIPROCITY_TOL = 1e-9
PASSIVE_TOL = 1e-9
LIMIT_RTOL = 0.01
F = np.geomspace(100.0, 5000.0, 40)
#: the stated design of tests/test_dampers.py (4 kg/m at 1 kHz, loss factor 0.35, both
#: directions, at the web; Thompson 2009, Section 7.6)
DESIGN = {"damper.mass": 4.0, "damper.frequency": 1000.0, "damper.loss_factor": 0.35,
          "damper.direction": "both", "damper.point": "web"}
PERIODIC = {"support.layout": "periodic"}
#: these tests are about the absorber at the support cross-section (damper.bay_position's
#: default is midspan: tests/test_dampers_midspan.py)
BAY = {**PERIODIC, **DESIGN, "damper.layout": "per_bay", "damper.bay_position": "support"}


def _track(sets):
    return build_track(resolve_config("thesis-soft", sets))


def test_zero_mass_per_bay_damper_gives_todays_periodic_results_exactly():
    plain = _track(PERIODIC)
    off = _track({**BAY, "damper.mass": 0.0, "damper.stiffness": 3e7})
    assert off == plain  # no damper attached
    # without a damper its layout does not matter, on continuous track too
    assert _track({**DESIGN, "damper.mass": 0.0, "damper.layout": "per_bay"}) == _track({})
    zero = plain.with_(dampers=(RailDamper((TunedMass(0.0, 1000.0, 0.35),), "both",
                                           layout="per_bay", bay_position="support"),))
    a, b = solve_bloch(plain, F), solve_bloch(zero, F)
    assert np.array_equal(a.K, b.K) and np.array_equal(a.lam, b.lam)
    p = parse_point(plain.section, "y@pos1")
    assert np.array_equal(periodic_receptance(a, p, load_at=0.3).total,
                          periodic_receptance(b, p, load_at=0.3).total)


def test_per_bay_damper_is_a_point_stiffness_at_the_supports_and_passive():
    t = _track(BAY)
    plain = _track(PERIODIC)
    sol, ref = solve_bloch(t, F), solve_bloch(plain, F)
    (d,) = t.dampers
    Kd = sol.K - ref.K  # what the dampers add to one support: d K_d(w)
    np.testing.assert_allclose(Kd, d.foundation(t.dofs, 2 * np.pi * F) * 0.6, rtol=1e-12)
    diss = (Kd - np.conj(np.swapaxes(Kd, 1, 2))) / 2j
    eig = np.linalg.eigvalsh(diss)
    assert np.all(eig >= -PASSIVE_TOL * np.abs(eig).max())
    assert np.array_equal(sol.free.xi, ref.free.xi)  # the free bays carry no per-bay damper
    for spec in ("y@pos1", "z@pos2"):
        p = parse_point(t.section, spec)
        for x0 in (0.0, 0.3):
            y = periodic_receptance(sol, p, load_at=x0).mobility[:, 0]
            assert np.all(y.real > 0), (spec, x0)


def test_per_bay_damper_keeps_reciprocity():
    t = _track({**BAY, "damper.point": "y=0.02,z=0.01"})
    sol = solve_bloch(t, F)
    pts = [parse_point(t.section, s) for s in ("y@pos3", "z@pos2", "x@pos4")]
    for i, a in enumerate(pts):
        for b in pts[i + 1:]:
            ab = periodic_receptance(sol, a, b, load_at=0.1, positions=[0.45]).total
            ba = periodic_receptance(sol, b, a, load_at=0.45, positions=[0.1]).total
            np.testing.assert_allclose(ab, ba, rtol=RECIPROCITY_TOL,
                                       atol=RECIPROCITY_TOL * np.abs(ab).max())


def test_many_small_dampers_per_bay_tend_to_the_continuous_damper():
    base = _track(PERIODIC)
    sup = base.support.base
    p = parse_point(base.section, "y@pos1")
    dm = RailDamper((TunedMass(4.0, 1000.0, 0.35),), "both")
    errors = {}
    for n in (2, 4, 8):
        pad = replace(sup.pad, kx=sup.pad.kx / n, ky=sup.pad.ky / n, kz=sup.pad.kz / n)
        fine = PeriodicSupport(replace(sup, pad=pad, sleeper_spacing=sup.sleeper_spacing / n))
        x = [0.0, 0.3, 1.2, 3.0]
        lumped = base.with_(support=fine, dampers=(replace(dm, layout="per_bay",
                                                             bay_position="support"),))
        spread = base.with_(support=fine, dampers=(dm,))
        a = periodic_receptance(solve_bloch(lumped, F), p, load_at=0.0, positions=x).total
        b = periodic_receptance(solve_bloch(spread, F), p, load_at=0.0, positions=x).total
        errors[n] = float(np.max(np.abs(a - b) / np.abs(b)))
    print("per-bay vs continuous damper, max relative difference:", errors)
    assert errors[8] < LIMIT_RTOL
    assert errors[4] < errors[2] / 2 and errors[8] < errors[4] / 2


def test_per_bay_damper_changes_the_periodic_track_near_tuning():
    t, plain = _track(BAY), _track(PERIODIC)
    p = parse_point(t.section, "y@pos1")
    a = np.abs(periodic_receptance(solve_bloch(t, F), p, load_at=0.3).total[:, 0])
    b = np.abs(periodic_receptance(solve_bloch(plain, F), p, load_at=0.3).total[:, 0])
    change = np.abs(20 * np.log10(a / b))
    assert change[(F > 700) & (F < 1400)].max() > 1.0  # dB, half an octave about tuning


def test_stiffness_tunes_as_the_frequency_does():
    m, f = 4.0, 800.0
    k = m * (2 * np.pi * f) ** 2
    by_f = _track({**DESIGN, "damper.frequency": f})
    by_k = _track({**DESIGN, "damper.frequency": 1000.0, "damper.stiffness": k})  # default f
    (a,), (b,) = by_f.dampers, by_k.dampers
    assert b.masses[0].frequency == pytest.approx(f, rel=TUNING_RTOL)
    w = 2 * np.pi * F
    np.testing.assert_allclose(b.foundation(by_k.dofs, w), a.foundation(by_f.dofs, w),
                               rtol=1e-9)
    agree = _track({**DESIGN, "damper.frequency": f, "damper.stiffness": k})
    assert agree.dampers[0].masses[0].frequency == pytest.approx(f, rel=TUNING_RTOL)
    second = _track({**DESIGN, "damper.mass_2": 2.0, "damper.stiffness_2": 2.0 * (2 * np.pi
                                                                               * 2500) ** 2})
    assert second.dampers[0].masses[1].frequency == pytest.approx(2500.0, rel=TUNING_RTOL)


@pytest.mark.parametrize("sets, field, words", [
    ({**DESIGN, "damper.frequency": 800.0, "damper.stiffness": 4.0 * (2 * np.pi * 1200) ** 2},
     "damper.stiffness", "one of damper.stiffness and damper.frequency"),
    ({**DESIGN, "damper.stiffness": 1e10}, "damper.stiffness", "within [100, 5000] Hz"),
    ({**DESIGN, "damper.layout": "per_bay"}, "damper.layout", "support.layout = periodic"),
    ({**BAY, "damper.layout": "everywhere"}, "damper.layout", "one of"),
])
def test_bad_tuning_or_layout_names_the_field(sets, field, words):
    with pytest.raises(InputError) as e:
        _track(sets)
    assert e.value.field == field and words in str(e.value)


def test_per_bay_damper_needs_periodic_supports_in_the_python_api_too():
    t = _track(DESIGN)
    with pytest.raises(InputError) as e:
        t.with_(dampers=(replace(t.dampers[0], layout="per_bay"),))
    assert e.value.field == "damper.layout"


def test_cli_contradicting_tuning_is_one_line(capsys):
    assert main(["cuton", "--set", "damper.mass=4", "--set", "damper.frequency=800",
                 "--set", "damper.stiffness=1e9"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "damper.stiffness" in err
