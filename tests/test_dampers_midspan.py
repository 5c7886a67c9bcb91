"""Rail dampers one per bay at mid-span on periodic track (issue 12, damper.bay_position).

Tolerances:
* ZERO_RTOL = 1e-12 (relative): a zero-mass absorber at mid-span is a scatterer with
  rho = 0, tau = I exactly; the extra half-bay pieces and star products change only the
  round-off (measured 7e-14 on the Bloch constants, 6e-15 on receptances);
* RECIPROCITY_TOL = 1e-9, PASSIVE_TOL = 1e-9: the bounds of tests/test_dampers_bay.py
  (round-off of the 2n x 2n solves; eigvalsh);
* truncated chain (independent check): a finite chain of N bays each side of the load
  misses the waves that run to its ends and back, at most |lambda|^(2 N) of the least
  decaying Bloch wave (the reflection at the end is below one in modulus) - the bound is
  computed per frequency, with a floor ROUNDOFF = 1e-9 for the dense solve of ~1400
  unknowns (measured: 5e-15 where the truncation bound is 1e-10);
* GRAM_TOL = 1e-5: trapezoid rule on a 2.5 mm grid over +-30 m, as tests/test_periodic_energy.py;
* LIMIT_RTOL = 0.01: n absorbers per bay of tests/test_dampers_bay.py (midpoint instead of
  trapezoid rule of the wave field: both second order in the spacing);
* 2 EDGE_RTOL (railmodel.periodic.bands): two band analyses each refine an edge to
  EDGE_RTOL of its frequency;
* BLOCH_TOL = 1e-8: u(d) = lambda u(0) of a Bloch wave through the two half bays
  (round-off of the scattering; waves with |lambda| < 1e-6 are round-off there).
"""

from dataclasses import replace

import numpy as np
import pytest

from railmodel import build_track, parse_point, resolve_config
from railmodel.cli import main
from railmodel.dampers import BAY_POSITIONS, RailDamper, TunedMass
from railmodel.errors import InputError
from railmodel.periodic import (PeriodicSupport, band_analysis, periodic_receptance,
                                solve_bloch, virtual_en15461)
from railmodel.periodic.bands import EDGE_RTOL
from railmodel.periodic.bloch import bay_damper_stiffness
from railmodel.periodic.energy import RADIATING_ROWS, rail_gram, support_gram
from railmodel.response import Point

ZERO_RTOL = 1e-12
RECIPROCITY_TOL = 1e-9
PASSIVE_TOL = 1e-9
ROUNDOFF = 1e-9
GRAM_TOL = 1e-5
LIMIT_RTOL = 0.01
BLOCH_TOL = 1e-8
F = np.geomspace(100.0, 5000.0, 40)
#: the stated design of tests/test_dampers.py (4 kg/m at 1 kHz, loss factor 0.35, both
#: directions, at the web; Thompson 2009, Section 7.6)
DESIGN = {"damper.mass": 4.0, "damper.frequency": 1000.0, "damper.loss_factor": 0.35,
          "damper.direction": "both", "damper.point": "web"}
PERIODIC = {"support.layout": "periodic"}
MID = {**PERIODIC, **DESIGN, "damper.layout": "per_bay", "damper.bay_position": "midspan"}
SUP = {**MID, "damper.bay_position": "support"}
#: a heavily damped track (every Bloch wave decays > 3 dB/m at the test frequencies) for the
#: checks against finite sums: the truncation is then negligible at a few tens of metres
DAMPED = {"rail.loss_factor": 0.3, "pad.kx": 5e8, "pad.ky": 5e8, "pad.kz": 5e8,
          "pad.eta_x": 1.0, "pad.eta_y": 1.0, "pad.eta_z": 1.0}


def _track(sets):
    return build_track(resolve_config("thesis-soft", sets))


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_default_per_bay_position_is_midspan_and_zero_mass_gives_todays_results():
    default = {k: v for k, v in MID.items() if k != "damper.bay_position"}
    assert _track(default).dampers[0].bay_position == "midspan"
    plain = _track(PERIODIC)
    assert _track({**MID, "damper.mass": 0.0}) == plain  # no damper attached
    zero = plain.with_(dampers=(RailDamper((TunedMass(0.0, 1000.0, 0.35),), "both",
                                           layout="per_bay", bay_position="midspan"),))
    a, b = solve_bloch(plain, F), solve_bloch(zero, F)
    assert a.pieces == 1 and b.pieces == 2  # the zero absorber goes through the new pieces
    assert np.array_equal(a.K, b.K)
    np.testing.assert_allclose(b.lam, a.lam, rtol=ZERO_RTOL, atol=ZERO_RTOL)
    np.testing.assert_allclose(b.T, a.T, rtol=0, atol=ZERO_RTOL * np.abs(a.T).max())
    p = parse_point(plain.section, "y@pos1")
    q = parse_point(plain.section, "z@pos2")
    x = np.array([-1.3, -0.1, 0.1, 0.2, 0.3, 0.35, 0.5, 0.9, 3.0])
    for x0 in (0.0, 0.1, 0.3, 0.45, 0.6):
        for r in (p, q):  # vertical and lateral (decoupled on the symmetric rail)
            ra = periodic_receptance(a, r, r, x0, x).total
            rb = periodic_receptance(b, r, r, x0, x).total
            assert _rel(rb, ra) < ZERO_RTOL, (x0, r)
    assert _rel(b.wave_field([0.0, 0.2, 0.3, 0.45]), a.wave_field([0.0, 0.2, 0.3, 0.45])) \
        < ZERO_RTOL
    for x0 in (0.1, 0.45):
        assert _rel(rail_gram(b, [p, q], x0), rail_gram(a, [p, q], x0)) < ZERO_RTOL
        assert _rel(support_gram(b, [p], x0), support_gram(a, [p], x0)) < ZERO_RTOL
    # the stop bands through the mid-span cell's pencil: edges refined to EDGE_RTOL each
    ba, bb = band_analysis(plain), band_analysis(zero)
    assert len(ba.edges) == len(bb.edges) and ba.pinned_pinned.keys() == bb.pinned_pinned.keys()
    for ea, eb in zip(ba.edges, bb.edges):
        assert abs(ea.frequency - eb.frequency) <= 2 * EDGE_RTOL * ea.frequency


def test_midspan_damper_is_passive_and_reciprocal():
    t = _track({**MID, "damper.point": "y=0.02,z=0.01"})
    sol = solve_bloch(t, F)
    assert sol.pieces == 2
    # its point stiffness d K_d(w) dissipates
    Km = sol.mid.K
    np.testing.assert_allclose(Km, t.dampers[0].foundation(t.dofs, 2 * np.pi * F) * 0.6,
                               rtol=1e-12)
    eig = np.linalg.eigvalsh((Km - np.conj(np.swapaxes(Km, 1, 2))) / 2j)
    assert np.all(eig >= -PASSIVE_TOL * np.abs(eig).max())
    for spec in ("y@pos1", "z@pos2", "x@pos4"):
        p = parse_point(t.section, spec)
        for x0 in (0.0, 0.1, 0.3, 0.45):  # at a support, either side of the damper, on it
            y = periodic_receptance(sol, p, load_at=x0).mobility[:, 0]
            assert np.all(y.real > 0), (spec, x0)
    pts = [parse_point(t.section, s) for s in ("y@pos3", "z@pos2", "x@pos4")]
    # (a, b): the damper between them, the same half bay, across a support into the next bay
    pairs = ((0.1, 0.45), (0.05, 0.25), (0.4, 0.55), (0.1, 1.05))
    for xa, xb in pairs:
        for i, a in enumerate(pts):
            for b in pts[i:]:
                # load at xa, response at xb == load at xb, response at xa (shifted bays)
                sb = xb - np.floor(xb / 0.6) * 0.6
                shift = xb - sb
                ab = periodic_receptance(sol, a, b, load_at=xa, positions=[xb]).total
                ba = periodic_receptance(sol, b, a, load_at=sb, positions=[xa - shift]).total
                np.testing.assert_allclose(ab, ba, rtol=RECIPROCITY_TOL,
                                           atol=RECIPROCITY_TOL * np.abs(ab).max())


def _finite_chain(t, sol, force, response, x0, X, n_bays):
    """Receptance by superposition of the free rail's Green's matrix G(x) (bloch module
    docstring) with unknown point forces at 2 n_bays + 1 supports and the mid-span dampers
    between them: u_i = G(x_i - x0) F - sum_j G(x_i - x_j) K_j u_j, solved densely."""
    d = sol.spacing
    w = 2 * np.pi * sol.frequency
    Km = bay_damper_stiffness(t, w, position="midspan")  # d K_d(w), not the cell code's
    phi, xi, E, S = sol.free.psi, sol.free.xi, sol.E, sol.signature

    def G(x):
        x = np.asarray(x, dtype=float)
        g = np.einsum("fdw,fxw,fwe->fxde", phi, np.exp(-1j * xi[:, None, :] *
                                                       np.abs(x)[None, :, None]), E)
        neg = x < 0
        g[:, neg] = S[None, None, :, None] * g[:, neg] * S[None, None, None, :]
        return g

    xs = np.concatenate([np.arange(-n_bays, n_bays + 1) * d,
                         (np.arange(-n_bays, n_bays) + 0.5) * d])
    K = np.concatenate([np.repeat(sol.K[:, None], 2 * n_bays + 1, axis=1),
                        np.repeat(Km[:, None], 2 * n_bays, axis=1)], axis=1)
    nf, m, n = xi.shape[0], xs.size, phi.shape[1]
    Gm = G((xs[:, None] - xs[None, :]).ravel()).reshape(nf, m, m, n, n)
    A = np.eye(m * n)[None] + np.einsum("fijab,fjbc->fiajc", Gm, K).reshape(nf, m * n, m * n)
    Fv = force.vector(sol.dofs)
    rhs = np.einsum("fxde,e->fxd", G(xs - x0), Fv).reshape(nf, m * n)
    u = np.linalg.solve(A, rhs[:, :, None])[:, :, 0].reshape(nf, m, n)
    f = -np.einsum("fjab,fjb->fja", K, u)
    X = np.asarray(X, dtype=float)
    GX = G((X[:, None] - xs[None, :]).ravel()).reshape(nf, X.size, m, n, n)
    ux = np.einsum("fxde,e->fxd", G(X - x0), Fv) + np.einsum("fxjde,fje->fxd", GX, f)
    return np.einsum("d,fxd->fx", response.vector(sol.dofs), ux)


def test_midspan_damper_response_equals_a_finite_chain_of_point_forces():
    """Independent of the new cell code: the free rail's Green's matrix with the forces of
    a long finite chain of supports and mid-span dampers (damped track, off-centre damper:
    every DOF coupled)."""
    t = _track({**MID, **DAMPED, "damper.point": "y=0.02,z=0.01"})
    f = np.array([150.0, 800.0, 1000.0, 1250.0, 4000.0])
    sol = solve_bloch(t, f)
    n_bays = 25
    bound = np.maximum(np.max(np.abs(sol.lam), axis=1) ** (2 * n_bays), ROUNDOFF)
    p, q = parse_point(t.section, "y@pos1"), parse_point(t.section, "z@pos2")
    # the load point, its half bay towards the damper, across the damper, the next bay,
    # across the support into the previous bay
    X = [0.12, 0.25, 0.42, 0.78, -0.35, 2.1]
    worst = []
    for x0 in (0.12, 0.45):  # load on either side of the damper
        for r in (p, q):
            ref = _finite_chain(t, sol, p, r, x0, X, n_bays)
            got = periodic_receptance(sol, p, r, x0, X).total
            err = np.max(np.abs(got - ref), axis=1) / np.max(np.abs(ref), axis=1)
            worst.append(err)
            assert np.all(err < bound), (x0, err, bound)
    print("mid-span damper vs finite chain of", n_bays, "bays each side: max relative "
          "difference per frequency", np.max(worst, axis=0), "bound", bound)


def test_rail_and_support_grams_with_a_midspan_damper_equal_the_finite_sums():
    t = _track({**MID, **DAMPED})
    f = np.array([300.0, 1000.0])
    sol = solve_bloch(t, f)
    loads = [parse_point(t.section, "y@pos3"), parse_point(t.section, "z@pos2")]
    for x0 in (0.17, 0.4):
        xs = np.linspace(-30.0, 30.0, 24001)
        h = np.stack([np.stack([periodic_receptance(sol, p, r, x0, xs).total
                                for r in RADIATING_ROWS], 1) for p in loads], 1)
        wt = np.full(xs.size, xs[1] - xs[0])
        wt[0] = wt[-1] = wt[0] / 2
        ref = np.einsum("fkrx,flsx,x->fklrs", h, np.conj(h), wt)
        got = rail_gram(sol, loads, x0)
        assert np.max(np.abs(got - ref)) < GRAM_TOL * np.max(np.abs(ref)), x0
    p = loads[0]
    rows = [Point(d, 0.0, 0.0) for d in ("x", "y", "z", "rx", "ry", "rz")]
    xs = np.arange(-60, 61) * sol.spacing
    h = np.stack([periodic_receptance(sol, p, r, 0.4, xs).total for r in rows], 1)
    ref = np.einsum("fax,fbx->fab", h, np.conj(h))
    got = support_gram(sol, [p], 0.4)[:, 0, 0, :6, :6]
    assert np.max(np.abs(got - ref)) < 1e-8 * np.abs(ref).max()


def test_bloch_waves_with_a_midspan_damper_repeat_bay_to_bay():
    t = _track(MID)
    sol = solve_bloch(t, F)
    d = sol.spacing
    u = sol.wave_field([0.0, d])  # (nf, n_dof, 2, n_wave)
    keep = np.abs(sol.lam) > 1e-6
    lhs = u[:, :, 1, :]
    rhs = u[:, :, 0, :] * sol.lam[:, None, :]
    err = np.max(np.abs(lhs - rhs), axis=1) / np.max(np.abs(rhs), axis=1)
    assert np.all(err[keep] < BLOCH_TOL)
    # the chain from a damper: its fixed point R_m = rho_m + tau_m X_m N_m
    Qh = sol.mid.Qh
    Xm = Qh[:, :, None] * sol.R * Qh[:, None, :]
    Rm = sol.mid.rho + sol.mid.tau @ Xm @ sol.mid.N
    assert _rel(Rm, sol.mid.R) < BLOCH_TOL
    # the field is continuous across the damper
    h = d / 2
    v = sol.wave_field([h * (1 - 1e-9), h * (1 + 1e-9)])
    assert _rel(v[:, :, 1], v[:, :, 0]) < 1e-6


def test_many_small_midspan_dampers_tend_to_the_continuous_damper():
    base = _track(PERIODIC)
    sup = base.support.base
    p = parse_point(base.section, "y@pos1")
    dm = RailDamper((TunedMass(4.0, 1000.0, 0.35),), "both")
    mid_err, pos_err = {}, {}
    for n in (2, 4, 8):
        pad = replace(sup.pad, kx=sup.pad.kx / n, ky=sup.pad.ky / n, kz=sup.pad.kz / n)
        fine = PeriodicSupport(replace(sup, pad=pad, sleeper_spacing=sup.sleeper_spacing / n))
        x = [0.0, 0.3, 1.2, 3.0]
        run = {}
        for name, ds in (("midspan", replace(dm, layout="per_bay", bay_position="midspan")),
                         ("support", replace(dm, layout="per_bay", bay_position="support")),
                         ("continuous", dm)):
            sol = solve_bloch(base.with_(support=fine, dampers=(ds,)), F)
            run[name] = periodic_receptance(sol, p, load_at=0.0, positions=x).total
        ref = np.abs(run["continuous"])
        mid_err[n] = float(np.max(np.abs(run["midspan"] - run["continuous"]) / ref))
        pos_err[n] = float(np.max(np.abs(run["midspan"] - run["support"]) / ref))
    print("mid-span per-bay vs continuous damper, max relative difference:", mid_err,
          "mid-span vs support:", pos_err)
    assert mid_err[8] < LIMIT_RTOL and pos_err[8] < LIMIT_RTOL
    for e in (mid_err, pos_err):
        assert e[4] < e[2] / 2 and e[8] < e[4] / 2


def test_midspan_and_support_positions_agree_at_low_frequency_on_the_real_track():
    """d = 0.6 m: the positions differ less and less as the wavelength grows."""
    f = np.array([50.0, 100.0, 200.0, 300.0, 500.0])
    tm, ts = _track(MID), _track(SUP)
    p = parse_point(tm.section, "y@pos1")
    for x0 in (0.0, 0.3):
        ym = periodic_receptance(solve_bloch(tm, f), p, load_at=x0).total[:, 0]
        ys = periodic_receptance(solve_bloch(ts, f), p, load_at=x0).total[:, 0]
        diff = np.abs(ym - ys) / np.abs(ys)
        print("load at", x0, "m: |Y_mid - Y_support| / |Y_support| at", f, "Hz:", diff)
        assert np.all(np.diff(diff) > 0)


def test_midspan_damper_raises_decay_near_tuning_and_acts_on_the_pinned_pinned_mode():
    """Virtual EN 15461 (vertical, y@pos1) on thesis-soft with the stated design. The
    vertical pinned-pinned mode (1.07 kHz here) has nodes at the supports: an absorber at
    mid-span (its antinode) damps it, one at the support hardly."""
    plain, tm, ts = _track(PERIODIC), _track(MID), _track(SUP)
    p = parse_point(plain.section, "y@pos1")
    pp = band_analysis(plain).pinned_pinned["vertical"]
    dr = {k: virtual_en15461(t, p, fmin=400.0, fmax=2500.0)
          for k, t in (("none", plain), ("midspan", tm), ("support", ts))}
    fc = dr["none"].frequency
    k_pp = int(np.argmin(np.abs(np.log(fc / pp))))
    k_t = list(fc).index(1000)
    print("bands", fc, "\n" + "\n".join(f"{k}: {v.decay_rate}" for k, v in dr.items()))
    assert dr["midspan"].decay_rate[k_t] > dr["none"].decay_rate[k_t]
    assert dr["midspan"].decay_rate[k_pp] > dr["support"].decay_rate[k_pp]
    # the Bloch waves say the same: vertical bending wave i at the pinned-pinned frequency
    i = [solve_bloch(t, [pp]).decay_rate[0, 0] for t in (plain, tm, ts)]
    assert i[1] > i[2] > 0 and i[1] > i[0]


def test_rolling_noise_sees_the_midspan_damper():
    """The noise chain on periodic track (contact averaged over the bay): the absorbers
    lower the rail's vertical power in the 1 kHz band, more at mid-span (the pinned-pinned
    antinode) than at the supports."""
    from railmodel.noise import rolling_noise

    base = {"noise.fmin": 800.0, "noise.fmax": 1250.0, "noise.per_band": 2}
    out = {}
    for name, sets in (("none", PERIODIC), ("midspan", MID), ("support", SUP)):
        cfg = resolve_config("thesis-soft", {**sets, **base})
        r = rolling_noise(build_track(cfg), cfg)
        out[name] = r.power_db["rail_vertical"][list(r.frequency).index(1000)]
    print("rail vertical power, 1 kHz band, dB:", out)
    assert out["midspan"] < out["support"] < out["none"]


@pytest.mark.parametrize("value", ["quarter", "Midspan", 0.3, ""])
def test_bad_bay_position_names_the_field_value_and_choices(value):
    with pytest.raises(InputError) as e:
        _track({**MID, "damper.bay_position": value})
    assert e.value.field == "damper.bay_position"
    assert all(c in str(e.value) for c in BAY_POSITIONS)
    with pytest.raises(InputError) as e:
        RailDamper((TunedMass(4.0, 1000.0),), layout="per_bay", bay_position=value)
    assert e.value.field == "damper.bay_position"


def test_cli_bad_bay_position_is_one_line_exit_2(capsys):
    assert main(["wavedecay", "--set", "support.layout=periodic", "--set", "damper.mass=4",
                 "--set", "damper.layout=per_bay", "--set", "damper.bay_position=crib",
                 "--n", "4"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "damper.bay_position" in err and "crib" in err


def test_keys_table_lists_the_bay_position():
    from railmodel.cli import keys_table

    t = keys_table()
    k = t["key"].index("damper.bay_position")
    assert t["default"][k] == "midspan" and "support" in t["allowed"][k]
