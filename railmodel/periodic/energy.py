"""Spatial integrals of the periodic track's response: rail motion per metre over the whole rail.

For unit loads F_k at x0 (in bay 0) the Gram matrix of the rail's section
motion c = C U (rows of ``rows``, e.g. u_y, u_z, theta_x at the centroid)

    Int c_k(x) c_l(x)^H dx    over -inf < x < inf

is exact: bay 0 (which holds the load and its near field) by Gauss-Legendre
quadrature on [0, x0] and [x0, d]; every other bay in closed form,
Int_0^d e_i(s) e_j(s)* ds for the free-wave factors e = exp(-i xi s),
exp(-i xi (d - s)) (all bounded by 1), with the bay amplitudes summed over
m = 1, 2, ... by doubling the Stein sum X = sum_j T^j Y (T^j)^H (mirror
image for m <= -1). ``mean_square_velocity`` is omega^2 times its trace: the
rail's velocity squared integrated along the rail, m^3/s^2 per N^2 (divide
by a length for a mean per metre); ``bay_average`` averages any such result
over the load's position in the bay (a rolling contact). With mid-span
dampers a bay is two pieces of free rail (:mod:`railmodel.periodic.bloch`):
the closed form is summed over both, and bay 0's quadrature is split at the
damper too.
"""

from __future__ import annotations

import numpy as np

from ..response import Point
from .bloch import BlochSolution
from .response import _launch, periodic_receptance

__all__ = ["rail_gram", "support_gram", "mean_square_velocity", "bay_average", "RADIATING_ROWS"]

#: centroid motions that radiate (the 2D BEM's u_y, u_z, theta_x)
RADIATING_ROWS = (Point("y", 0.0, 0.0, "centroid"), Point("z", 0.0, 0.0, "centroid"),
                  Point("rx", 0.0, 0.0, "centroid"))
_GL = 48


def _gamma(xi, d):
    """Int_0^d e_i e_j* ds for e = [exp(-i xi s), exp(-i xi (d - s))], (nf, 2n, 2n)."""
    a = xi[:, :, None] - np.conj(xi)[:, None, :]
    b = xi[:, :, None] + np.conj(xi)[:, None, :]
    small_a = np.abs(a * d) < 1e-9
    same = np.where(small_a, d, (1 - np.exp(-1j * a * d)) / np.where(small_a, 1.0, 1j * a))
    num = np.exp(1j * np.conj(xi)[:, None, :] * d) - np.exp(-1j * xi[:, :, None] * d)
    small_b = np.abs(b * d) < 1e-9
    cross = np.where(small_b, d * np.exp(-1j * xi[:, :, None] * d),
                     num / np.where(small_b, 1.0, 1j * b))
    return np.block([[same, cross], [cross, same]])


def _stein(T, Y):
    """sum_j T^j Y (T^j)^H for Y (nf, k, k, n, n) by doubling."""
    X = Y.copy()
    P = T.copy()
    for _ in range(64):
        X = X + np.einsum("fij,fkljm,fnm->fklin", P, X, np.conj(P))
        if np.max(np.abs(P)) < 1e-17:
            break
        P = P @ P
    return X


def _first_bays(sol, loads, load_at):
    """Outgoing amplitudes of bay 1 and of bay -1 (mirrored) per unit load."""
    out = []
    P = sol.pieces
    for p in loads:
        j0, _, _, p_d, n_0, _, _ = _launch(sol, p.vector(sol.dofs), load_at)
        right = np.einsum("fij,fj->fi", sol.transmission(j0 + 1), p_d)
        left = np.einsum("fij,fj->fi", sol.transmission(j0), n_0)
        # out of bay 0: the leads leaving the support at d rightwards and at 0 leftwards
        right = _through(sol, right, j0 + 1, 1, P - 1 - j0)
        left = _through(sol, left, j0 - 1, -1, j0)
        out.append((right, left))
    return out


def _through(sol, lead, j, side, count):
    """The lead after crossing ``count`` pieces from piece j outwards, as in
    :func:`railmodel.periodic.response.walk`."""
    for _ in range(count):
        nxt = j + 1 if side == 1 else j  # the scatterer the lead runs into
        lead = np.einsum("fij,fj->fi", sol.transmission(nxt) * sol.Qp[:, None, :], lead)
        j += side
    return lead


def _bay_sums(sol, first):
    """sum over bays m >= 1 (and m <= -1) of a_m,k a_m,l^H, each (nf, k, k, n, n)."""
    sums = []
    for side in (0, 1):
        A = np.stack([f[side] for f in first], axis=1)  # (nf, k, n)
        sums.append(_stein(sol.T, np.einsum("fki,flj->fklij", A, np.conj(A))))
    return sums


def support_gram(sol: BlochSolution, loads, load_at: float) -> np.ndarray:
    """(nf, k, k, n, n): sum over all supports of U(x_m)_k U(x_m)_l^H (centroid DOFs)."""
    sig = sol.signature
    phi = sol.free.psi
    Qp = sol.Qp
    RQ = sol.reflection(1) * Qp[:, None, :]
    D = phi + (sig[None, :, None] * phi) @ (Qp[:, :, None] * RQ)  # U at a bay's start
    right, left = _bay_sums(sol, _first_bays(sol, loads, load_at))
    Ds = sig[None, :, None] * D
    return (np.einsum("fai,fklij,fbj->fklab", D, right, np.conj(D))
            + np.einsum("fai,fklij,fbj->fklab", Ds, left, np.conj(Ds)))


def rail_gram(sol: BlochSolution, loads, load_at: float, rows=RADIATING_ROWS) -> np.ndarray:
    """(nf, k, k, r, r): Int c_k c_l^H dx along the whole rail for unit loads ``loads``."""
    d = sol.spacing
    dofs = sol.dofs
    C = np.stack([r.vector(dofs) for r in rows])  # (r, n_dof)
    sig = sol.signature
    phi = sol.free.psi
    B = np.concatenate([np.einsum("rd,fdw->frw", C, phi),
                        np.einsum("rd,fdw->frw", C * sig, phi)], axis=2)  # (nf, r, 2n)
    n = sol.R.shape[1]
    first = _first_bays(sol, loads, load_at)
    G = _gamma(sol.free.xi, sol.piece_length)
    maps, _ = sol.piece_maps()
    Pms = [np.concatenate([right, left], axis=1) for right, left in maps]  # (nf, 2n, n)
    out = 0
    for side, X in enumerate(_bay_sums(sol, first)):
        # bays m <= -1 are mirror images: shapes S Phi and Phi swap places
        Bs = B if side == 0 else np.concatenate([B[:, :, n:], B[:, :, :n]], axis=2)
        for Pm in Pms:  # each piece of free rail of a bay
            Z = np.einsum("fai,fklij,fbj->fklab", Pm, X, np.conj(Pm))
            out = out + np.einsum("fra,fklab,fsb->fklrs", Bs, G[:, None, None] * Z,
                                  np.conj(Bs))
    # bay 0 by quadrature, split at the load and at the scatterers inside the bay
    t, w = np.polynomial.legendre.leggauss(_GL)
    cuts = sorted({0.0, load_at, d, *(k * sol.piece_length for k in range(1, sol.pieces))})
    segs = list(zip(cuts[:-1], cuts[1:]))
    xs, ws = [], []
    for a, b in segs:
        if b > a:
            xs.append(a + (b - a) * (t + 1) / 2)
            ws.append(w * (b - a) / 2)
    xs, ws = np.concatenate(xs), np.concatenate(ws)
    h = np.stack([np.stack([periodic_receptance(sol, p, r, load_at, xs).total for r in rows], 1)
                  for p in loads], 1)  # (nf, k, r, nx)
    out = out + np.einsum("fkrx,flsx,x->fklrs", h, np.conj(h), ws)
    return out


def mean_square_velocity(sol: BlochSolution, load: Point, load_at: float,
                         rows=RADIATING_ROWS) -> np.ndarray:
    """omega^2 Int |c(x)|^2 dx (nf,): the rail's motion rows squared along the whole rail."""
    g = rail_gram(sol, [load], load_at, rows)[:, 0, 0]
    return sol.omega ** 2 * np.real(np.trace(g, axis1=1, axis2=2))


def bay_average(fn, spacing: float, n: int = 6):
    """Mean of fn(x0) over the load position in a bay (Gauss-Legendre, n points)."""
    t, w = np.polynomial.legendre.leggauss(n)
    x = spacing * (t + 1) / 2
    return sum(wk / 2 * fn(xk) for xk, wk in zip(x, w))
