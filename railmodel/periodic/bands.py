"""Stop bands and pinned-pinned frequencies of the undamped periodic track from its Bloch constants.

The track is analysed with undamped supports and a residual rail loss
factor ``RESIDUAL_LOSS`` (1e-4: it makes the semi-infinite reflection
converge in pass bands and moves Im cos(k d) by O(1e-4)). In an undamped pass
band a Bloch wave has cos(k d) real in (-1, 1); it leaves the pass band
through cos(k d) = +1 (k d = 0) or -1 (k d = pi), or by meeting another
wave off the real axis (a complex pair). Edges are bracketed on a log-spaced
scan (600 points from 20 Hz to 5 kHz: 0.9 % steps) where a wave's Re cos(k d)
passes through +-1 between two real neighbours, and each bracket is refined
to ``EDGE_RTOL`` (1e-9 of the frequency) by a bracketing root finder
(Illinois regula falsi, all brackets at once: vectorised over frequency) on
Re cos(k d) -+ 1, evaluated by :func:`railmodel.periodic.bloch.cell_cos_kd`
(the cell's pencil, no semi-infinite chain: a few frequencies per step). The
root is the undamped edge up to O(RESIDUAL_LOSS^2) (~1e-8): the loss enters
cos(k d) at first order only in its imaginary part. Where the bracket
joins two branches (a wave leaving the pass band by a complex pair while
another comes in within one scan step, seen on monobloc track) no root is
followed and the scan's estimate (Re cos(k d) linear in ln f) stays. A stop
or pass band narrower than one scan step can still fall between two scan
points (the scan's resolution). The waves are split into the vertical/axial
set (Bloch waves named i, Ve, iii) and the lateral/torsional set (I, II, Le,
W); a stop band
of a set is an interval in which a wave of the set is cut off at k d = 0 or
pi between two pass bands.

**Pinned-pinned**: the edge of the set's first k d = pi stop band whose
standing wave has the smaller motion of the support point (vertical for the
vertical set, lateral for the lateral set) relative to mid-span: the mode
with nodes at the supports, whose frequency the translational support
stiffness cannot change (the other edge has antinodes there); the standing
wave is taken at the scan point on the pass-band side of the edge.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..support import foot_transform
from .bloch import cell_cos_kd, solve_bloch

__all__ = ["BandEdge", "StopBand", "band_analysis", "RESIDUAL_LOSS", "VERTICAL_SET",
           "EDGE_RTOL"]

RESIDUAL_LOSS = 1e-4
EDGE_RTOL = 1e-9  # band edges: bracket width / frequency at which the refinement stops
_FUN_TOL = 1e-6  # |Re cos(k d) -+ 1| at a refined edge (a jump between waves: above it)
_MAX_ITER = 16  # steps at the most (a 0.9 % bracket needs 5-11 here; a jump: NaN)
VERTICAL_SET = ("i", "Ve", "iii")
_REAL_TOL = 0.02  # |Im cos(kd)| below this counts as real (undamped pass/stop band)


@dataclass(frozen=True)
class BandEdge:
    frequency: float  # Hz
    group: str  # vertical | lateral
    wave: str  # Bloch wave name
    kd: str  # "0" or "pi"
    opening: bool  # True: a pass band starts above this frequency
    node_ratio: float  # support-point / mid-span amplitude of the standing wave


@dataclass(frozen=True)
class StopBand:
    group: str
    kd: str
    lower: float
    upper: float


@dataclass(frozen=True)
class BandAnalysis:
    edges: tuple
    stop_bands: tuple
    pinned_pinned: dict  # group -> Hz (missing when none below fmax)


def _group(label: str) -> str:
    return "vertical" if label in VERTICAL_SET else "lateral"


def band_analysis(track, model: str = "coupled", fmin: float = 20.0, fmax: float = 5000.0,
                  n: int = 600) -> BandAnalysis:
    """Band edges, stop bands and pinned-pinned frequencies of a periodic track (memoised)."""
    key = (track, model, fmin, fmax, n)
    hit = _MEMO.get(key)
    if hit is None:
        hit = _MEMO[key] = _band_analysis(track, model, fmin, fmax, n)
        while len(_MEMO) > 16:
            _MEMO.pop(next(iter(_MEMO)))
    return hit


_MEMO: dict = {}


def _refine_edges(track, model, x_lo, x_hi, nu_lo, nu_hi, target, follow, xtol=EDGE_RTOL,
                  max_iter=_MAX_ITER):
    """ln f of the roots of Re cos(k d) - target in the brackets [x_lo, x_hi] (ln f).

    ``nu_lo``, ``nu_hi``: the wave's cos(k d) at the ends (Re - target of
    opposite signs). All brackets step at once (one pencil evaluation of the
    trial frequencies per step: vectorised over frequency). The pencil's waves
    come unordered: where ``follow`` (per bracket) the wave of a bracket is
    the cos(k d) nearest to the value interpolated between the bracket's
    current ends, which follows the branch as the bracket shrinks; elsewhere
    the one nearest to the target. Regula falsi with the Illinois modification (the value of
    an end kept twice in a row is halved): the bracket always holds a root and
    shrinks superlinearly; a bracket stops when narrower than ``xtol`` or when
    two estimates in a row differ by less than ``xtol`` / 10 (in ln f: a
    relative error of the frequency below ``xtol``). An estimate where
    Re cos(k d) still misses the target by more than ``_FUN_TOL`` closed on
    a jump between two waves, not on a root (two waves meet the target within
    one scan step): it is NaN.
    """
    lo, hi = np.array(x_lo, dtype=float), np.array(x_hi, dtype=float)
    v_lo, v_hi = np.array(nu_lo, dtype=complex), np.array(nu_hi, dtype=complex)
    g_lo, g_hi = v_lo.real - target, v_hi.real - target
    side = np.zeros(lo.size, dtype=int)  # +1: hi was kept at the last step, -1: lo
    x = np.full(lo.size, np.nan)
    gx = np.full(lo.size, np.inf)
    live = np.arange(lo.size)
    for _ in range(max_iter):
        if not live.size:
            break
        a, b, ga, gb = lo[live], hi[live], g_lo[live], g_hi[live]
        den = np.where(gb != ga, gb - ga, 1.0)
        xs = np.where(gb != ga, (a * gb - b * ga) / den, 0.5 * (a + b))
        xs = np.clip(xs, a, b)
        step = np.abs(xs - x[live])
        x[live] = xs
        # solve_waves takes increasing frequencies; the pencil is shifted to the target
        xu, first, inv = np.unique(xs, return_index=True, return_inverse=True)
        cands = cell_cos_kd(track, np.exp(xu), model, damped=False,
                            rail_loss_factor=RESIDUAL_LOSS, shift=target[live][first])[inv]
        t = (xs - a) / np.where(b > a, b - a, 1.0)
        pred = v_lo[live] + t * (v_hi[live] - v_lo[live])
        ref = np.where(follow[live], pred, target[live])
        v = cands[np.arange(live.size), np.argmin(np.abs(cands - ref[:, None]), axis=1)]
        g = v.real - target[live]
        gx[live] = np.abs(g)
        up = np.sign(g) == np.sign(ga)  # the root is in [xs, b]: lo moves up
        mv = live[up]
        lo[mv], g_lo[mv], v_lo[mv] = xs[up], g[up], v[up]
        mv = live[~up]
        hi[mv], g_hi[mv], v_hi[mv] = xs[~up], g[~up], v[~up]
        g_hi[live[up & (side[live] == 1)]] *= 0.5
        g_lo[live[~up & (side[live] == -1)]] *= 0.5
        side[live] = np.where(up, 1, -1)
        done = (g == 0) | (hi[live] - lo[live] <= xtol) | (step < 0.1 * xtol)
        live = live[~done]
    return np.where(gx < _FUN_TOL, x, np.nan)


def _node_ratio(sol, k, c, Tf, row, d):
    """Support-point / mid-span amplitude of Bloch wave c at frequency index k."""
    if sol.mid is not None:  # the bay holds two pieces: the general field
        u = Tf[row] @ sol.wave_field([0.0, 0.5 * d])[k][:, :, c]
        return float(abs(u[0]) / max(abs(u[1]), 1e-300))
    xi, phi = sol.free.xi[k], sol.free.psi[k]
    v = sol.vectors[k][:, c]
    vm = (sol.R[k] * sol.Q[k][None, :]) @ v
    s = np.array([0.0, 0.5 * d])
    ep = np.exp(-1j * xi[None, :] * s[:, None])  # (ns, n)
    em = np.exp(-1j * xi[None, :] * (d - s)[:, None])
    sphi = sol.signature[:, None] * phi
    u = Tf[row] @ (phi @ (ep * v).T + sphi @ (em * vm).T)  # (ns,)
    return float(abs(u[0]) / max(abs(u[1]), 1e-300))


def _band_analysis(track, model, fmin, fmax, n) -> BandAnalysis:
    f = np.geomspace(fmin, fmax, n)
    sol = solve_bloch(track, f, model, damped=False, rail_loss_factor=RESIDUAL_LOSS)
    nu = sol.cos_kd
    real = np.abs(nu.imag) < _REAL_TOL
    passing = real & (np.abs(nu.real) <= 1.0)
    d = sol.spacing
    y_s, z_s = track.support.support_point(sol.track.section)
    Tf = foot_transform(y_s, z_s, sol.dofs)
    found = []  # (j, c, target, k)
    for c, lab in enumerate(sol.labels):
        p = passing[:, c]
        for j in np.flatnonzero(p[1:] != p[:-1]):
            a, b = nu[j, c].real, nu[j + 1, c].real
            target = 1.0 if abs(a + b - 2.0) < abs(a + b + 2.0) else -1.0
            if not (real[j, c] and real[j + 1, c]) or (a - target) * (b - target) > 0:
                continue  # a complex pair forms or dissolves: not a k d = 0 / pi edge
            found.append((j, c, target, j if p[j] else j + 1))  # k: the pass-band side
    if found:
        j, c, target, _ = (np.array(v) for v in zip(*found))
        lf = np.log(f)
        # each bracket twice: following the branch and, where that fails, the wave
        # nearest to the target (in the same pencil evaluations)
        m = j.size
        two = np.concatenate
        lx = _refine_edges(track, model, two([lf[j]] * 2), two([lf[j + 1]] * 2),
                           two([nu[j, c]] * 2), two([nu[j + 1, c]] * 2), two([target] * 2),
                           np.arange(2 * m) < m)
        lx = np.where(np.isnan(lx[:m]), lx[m:], lx[:m])
        # the scan's estimate (Re cos(k d) linear in ln f) where the root was not followed
        a, b = nu[j, c].real, nu[j + 1, c].real
        scan = lf[j] + (target - a) / (b - a) * (lf[j + 1] - lf[j])
        fe = np.exp(np.where(np.isnan(lx), scan, lx))
    edges = []
    for e, (j, c, target, k) in enumerate(found):
        lab = sol.labels[c]
        row = 1 if _group(lab) == "vertical" else 2
        edges.append(BandEdge(float(fe[e]), _group(lab), lab, "0" if target > 0 else "pi",
                              bool(passing[j + 1, c]), _node_ratio(sol, k, c, Tf, row, d)))
    edges.sort(key=lambda e: e.frequency)
    bands = []
    for g in ("vertical", "lateral"):
        for kd in ("0", "pi"):
            es = [e for e in edges if e.group == g and e.kd == kd]
            for e0, e1 in zip(es[:-1], es[1:]):
                if not e0.opening and e1.opening and e0.wave == e1.wave:
                    bands.append(StopBand(g, kd, e0.frequency, e1.frequency))
    bands.sort(key=lambda b: b.lower)
    pp = {}
    for g in ("vertical", "lateral"):
        first = [b for b in bands if b.group == g and b.kd == "pi"]
        if first:
            pair = [e for e in edges if e.group == g and e.kd == "pi"
                    and e.frequency in (first[0].lower, first[0].upper)]
            pp[g] = min(pair, key=lambda e: e.node_ratio).frequency
    return BandAnalysis(edges=tuple(edges), stop_bands=tuple(bands), pinned_pinned=pp)
