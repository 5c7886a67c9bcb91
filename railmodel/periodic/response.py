"""Forced response of the infinite periodic track: a load anywhere in a bay, response anywhere.

The load F (centroid load of a section point, as in :mod:`railmodel.response`)
acts at x0 in bay 0 (0 <= x0 <= d, supports at x = n d). With the
semi-infinite chains on both sides described by the same reflection R
(mirror symmetry), the waves leaving the supports at x = 0 (a+) and x = d
(a-) solve

    a+ = R (Q a- + e^{-i xi x0} E S F),   a- = R (Q a+ + e^{-i xi (d - x0)} E F),

a 2n x 2n system per frequency (R Q is a contraction, so it is well
conditioned). Bay m >= 1 carries a+_m = T^(m-1) N p and a-_m = R Q a+_m with
p = Q a+ + e^{-i xi (d - x0)} E F the waves arriving at the support x = d;
bays m <= -1 are the mirror image. No truncation and no integral over the
Bloch wavenumber are needed: the result is the exact response of the
infinite periodic track (the Bloch-wavenumber integral of the lattice
Green's matrix evaluated in closed form).

With mid-span dampers (:mod:`railmodel.periodic.bloch`) the same holds piece
by piece: the load sits in one half bay between a support and a damper, the
two chains seen from it have their own reflections (R from a support, R_m
from a damper), and the waves walk outwards half bay by half bay through the
scatterers' transmissions N, N_m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..response import Point
from .bloch import BlochSolution

__all__ = ["PeriodicResponse", "periodic_receptance", "load_position", "LOAD_POSITIONS", "walk"]

LOAD_POSITIONS = ("midspan", "sleeper")


def load_position(spec, spacing: float, field: str = "--load-position") -> float:
    """``midspan`` | ``sleeper`` | metres from a support (0..d) -> x0 in m."""
    if isinstance(spec, str):
        s = spec.strip().lower()
        if s == "midspan":
            return 0.5 * spacing
        if s == "sleeper":
            return 0.0
        try:
            value = float(s)
        except ValueError:
            raise InputError(field, spec, f"midspan, sleeper or metres from a support in "
                             f"[0, {spacing:g}]") from None
    else:
        value = spec
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not np.isfinite(value) or not 0.0 <= value <= spacing:
        raise InputError(field, spec, f"midspan, sleeper or metres from a support in "
                         f"[0, {spacing:g}] (the bay)")
    return float(value)


@dataclass(frozen=True)
class PeriodicResponse:
    """Receptance from a load at ``load_position`` to ``positions`` (m, from a support).

    ``total`` (n_freq, n_pos) in m/N (rad/N, ... as for the continuous model).
    """

    frequency: np.ndarray
    load_position: float
    positions: np.ndarray
    total: np.ndarray
    force: Point
    response: Point

    @property
    def omega(self):
        return 2 * np.pi * self.frequency

    def value(self, kind: str = "mobility") -> np.ndarray:
        if kind not in ("receptance", "mobility", "accelerance"):
            raise InputError("kind", kind, "receptance, mobility or accelerance")
        w = self.omega[:, None]
        return self.total * {"receptance": 1.0, "mobility": 1j * w, "accelerance": -(w ** 2)}[kind]

    @property
    def mobility(self):
        return self.value("mobility")


def _launch(sol: BlochSolution, F: np.ndarray, x0: float):
    """The load's piece j0 and its amplitudes: (j0, a+, a-, waves arriving at its right
    end, waves arriving at its left end, E F, E S F); a+ leaves the scatterer at j0 h
    rightwards, a- the one at (j0 + 1) h leftwards (h = piece length)."""
    h = sol.piece_length
    j0 = min(int(x0 // h), sol.pieces - 1)
    xi = sol.free.xi
    sig = sol.signature
    EF = np.einsum("fwd,d->fw", sol.E, F)
    ESF = np.einsum("fwd,d->fw", sol.E, sig * F)
    e0 = np.exp(-1j * xi * (x0 - j0 * h)) * ESF
    ed = np.exp(-1j * xi * ((j0 + 1) * h - x0)) * EF
    nf, n = xi.shape
    Qp = sol.Qp
    RL, RR = sol.reflection(j0), sol.reflection(j0 + 1)
    big = np.zeros((nf, 2 * n, 2 * n), dtype=complex)
    eye = np.eye(n)
    big[:, :n, :n] = eye
    big[:, n:, n:] = eye
    big[:, :n, n:] = -RL * Qp[:, None, :]
    big[:, n:, :n] = -RR * Qp[:, None, :]
    rhs = np.concatenate([np.einsum("fij,fj->fi", RL, e0),
                          np.einsum("fij,fj->fi", RR, ed)], axis=1)
    a = np.linalg.solve(big, rhs[:, :, None])[:, :, 0]
    ap, am = a[:, :n], a[:, n:]
    p_d = Qp * ap + ed
    n_0 = Qp * am + e0
    return j0, ap, am, p_d, n_0, EF, ESF


def walk(sol: BlochSolution, lead: np.ndarray, j: int, side: int, count: int):
    """Amplitudes of ``count`` pieces outwards from the load, (piece, outgoing, returning).

    ``lead`` leaves a scatterer outwards into piece j (rightwards for ``side`` = 1, at
    the piece's start; leftwards for -1, at its end); the returning waves are the far
    chain's reflection of it. ``lead`` may carry trailing axes."""
    Qp = sol.Qp
    mv = "fij,fj...->fi..."
    for _ in range(count):
        nxt = j + 1 if side == 1 else j  # the scatterer the lead runs into
        yield j, lead, np.einsum(mv, sol.reflection(nxt) * Qp[:, None, :], lead)
        lead = np.einsum(mv, sol.transmission(nxt) * Qp[:, None, :], lead)
        j += side


def periodic_receptance(sol: BlochSolution, force: Point, response: Point | None = None,
                        load_at: float = 0.0, positions=None) -> PeriodicResponse:
    """Receptance of the infinite periodic track: load at ``load_at``, responses at ``positions``.

    ``load_at`` in metres from a support (0..d); ``positions`` along the rail
    in metres from the same support (any real numbers; default: the load
    point). Arrays are frequency-first, (n_freq, n_pos).
    """
    d = sol.spacing
    x0 = load_position(load_at, d, "load position")
    response = force if response is None else response
    x = np.atleast_1d(np.asarray(x0 if positions is None else positions, dtype=float))
    if x.ndim != 1 or not np.all(np.isfinite(x)):
        raise InputError("distance", positions, "finite positions in metres")
    dofs = sol.dofs
    F = force.vector(dofs)
    r = response.vector(dofs)
    sig = sol.signature
    j0, ap, am, p_d, n_0, EF, ESF = _launch(sol, F, x0)
    xi = sol.free.xi
    h = sol.piece_length
    rphi = np.einsum("d,fdw->fw", r, sol.free.psi)
    rsphi = np.einsum("d,fdw->fw", r * sig, sol.free.psi)
    out = np.empty((xi.shape[0], x.size), dtype=complex)
    piece = np.floor(x / h).astype(int)
    s_all = x - piece * h

    def field(a_p, a_m, s):
        ep = np.exp(-1j * xi[:, None, :] * s[None, :, None])
        em = np.exp(-1j * xi[:, None, :] * (h - s)[None, :, None])
        return (np.einsum("fw,fsw,fw->fs", rphi, ep, a_p)
                + np.einsum("fw,fsw,fw->fs", rsphi, em, a_m))

    sel = piece == j0
    if sel.any():
        s = s_all[sel]
        v = field(ap, am, s)
        right = s >= x0 - j0 * h
        if right.any():
            e = np.exp(-1j * xi[:, None, :] * (x[sel][right] - x0)[None, :, None])
            v[:, right] += np.einsum("fw,fsw,fw->fs", rphi, e, EF)
        if (~right).any():
            e = np.exp(-1j * xi[:, None, :] * (x0 - x[sel][~right])[None, :, None])
            v[:, ~right] += np.einsum("fw,fsw,fw->fs", rsphi, e, ESF)
        out[:, sel] = v
    for side, start, first in ((1, p_d, j0 + 1), (-1, n_0, j0 - 1)):
        beyond = (piece - j0) * side
        if not (beyond >= 1).any():
            continue
        lead = np.einsum("fij,fj->fi", sol.transmission(j0 + (side == 1)), start)
        for j, go, back in walk(sol, lead, first, side, int(beyond.max())):
            here = piece == j
            if here.any():
                s = s_all[here]
                out[:, here] = field(go, back, s) if side == 1 else field(back, go, s)
    return PeriodicResponse(frequency=sol.frequency, load_position=x0, positions=x, total=out,
                            force=force, response=response)
