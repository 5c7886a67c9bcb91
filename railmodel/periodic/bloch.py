"""Bloch waves of a rail on periodic supports: free-wave scattering, reflection, Bloch constants.

Conventions of :mod:`railmodel.waves`: exp(i(wt - xi x)); the n free waves of
the unsupported rail decay in +x (Im xi < 0), shapes Phi (columns psi_n); the
free rail's Green's matrix is (eq. 5.3 with -i, physics-notes)

    G(x) = Phi diag(exp(-i xi |x|)) E  (x >= 0),   G(x) = S G(-x) S  (x < 0),
    E = -i diag(1 / (psi_L,n A'(xi_n) psi_R,n)) Psi_L,

so a centroid load P at x_p launches positive-going waves of amplitudes E P
and negative-going waves (shapes S Phi) of amplitudes E S P.

**Field in a bay** x_m <= x <= x_m + d: U = Phi e^{-i xi (x - x_m)} a+ +
S Phi e^{-i xi (x_m + d - x)} a-; both amplitudes are referenced at the end
they leave from, so every exponential has modulus <= 1 (no exp(+|Im xi| d),
which is what keeps the method exact and well conditioned at 5 kHz with
free waves decaying by e^-60 across a bay).

**One support** (stiffness K per support at the centroid, K = K_found d) is a
mirror-symmetric scatterer: waves b+ (arriving from the left) and b- (from
the right) give U_m = W (Phi b+ + S Phi b-), W = (I + G(0) K)^-1, a support
force -K U_m and outgoing waves tau b+ + rho b- (rightwards) and
rho b+ + tau b- (leftwards) with tau = I - E K W Phi, rho = -E K W S Phi.

Rail dampers with ``layout = per_bay`` (:mod:`railmodel.dampers`) at
``bay_position = support`` add their point stiffness d K_d(w) at each support
to K; continuous ones stay in the free rail's waves. At ``midspan`` the
absorber is a point scatterer of its own at x = (m + 1/2) d, built like a
support with K_m = d K_d(w) (``rho_m``, ``tau_m``): the track is then a chain
of **pieces** of free rail of length h = d/2 between scatterers alternating
support, damper, support, ... (one piece per bay without it, h = d). Each
scatterer type has its own semi-infinite chain reflection (``R`` from a
support, ``R_m`` from a damper) and transmission into the next piece
(``N``, ``N_m``); the field in a piece is as in a bay above with h for d.
Two point springs at one x are one spring of the summed stiffness, so the
doubling cell becomes the symmetric [damper/2, half bay, support, half bay,
damper/2] (Redheffer star products of the pieces), whose chain reflection
starts with half a damper; the other half is starred on in front to give R_m.

**Semi-infinite chain**: the reflection R of the supports m + 1, m + 2, ...
(a- = R Q a+, Q = diag exp(-i xi d)) is the fixed point
R = rho + tau X (I - rho X)^-1 tau, X = Q R Q, found by doubling the
scattering matrix of the symmetric cell [half bay, support, half bay]
(Redheffer star products: after k steps the chain of 2^k supports), which
converges for any damped track; the error after k steps is of order
|lambda|^(2^(k+1)) of the least decaying Bloch wave.

**Bloch waves**: the positive-going amplitudes of consecutive bays of the
right-decaying solution are a+_{m+1} = T a+_m with T = N Q (with a mid-span
damper T = N Qh N_m Qh, Qh = exp(-i xi d/2)),
N = (I - rho X)^-1 tau. Its n eigenvalues are the Bloch propagation
constants lambda = exp(-i k d) with |lambda| < 1 (the other n are 1/lambda by
symmetry); k = i ln(lambda) / d has Re k folded into [-pi/d, pi/d) and
Im k < 0. Each Bloch wave is named after the free wave that carries most of
its kinetic energy (a one-to-one assignment per frequency), so the columns
follow the free-wave labels (i, Ve, iii, I, II, Le, W); the unfolded
wavenumber adds the multiple of 2 pi/d that brings Re k nearest to that free
wave's +-Re xi.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..classical import classical_track
from ..errors import InputError
from ..support import FreeRail
from ..track import Track
from ..waves import WaveSet, solve_waves
from .support import PeriodicSupport, is_periodic

__all__ = ["BlochSolution", "MidspanScatterer", "solve_bloch", "periodic_parts",
           "bay_damper_stiffness", "cell_cos_kd", "MAX_DOUBLINGS"]

#: cap on the doubling steps (2^60 supports: converged for any loss factor > 1e-15)
MAX_DOUBLINGS = 60
_TOL = 1e-13


def periodic_parts(track: Track, model: str = "coupled"):
    """(free-rail track, PeriodicSupport, model track) of a periodic track.

    ``model`` is ``coupled`` or ``timoshenko`` (the classical beams of
    :mod:`railmodel.classical` on the same discrete supports).
    """
    if not is_periodic(track):
        raise InputError("support.layout", "continuous", "periodic for a Bloch-wave analysis")
    if model not in ("coupled", "timoshenko"):
        raise InputError("--model", model, "coupled or timoshenko")
    sup = track.support
    if model == "timoshenko":
        cont = tuple(d for d in track.dampers if not getattr(d, "per_bay", False))
        ct = classical_track(track.with_(support=sup.base, dampers=cont))
        mt = ct.with_(support=PeriodicSupport(ct.support), dampers=track.dampers)
    else:
        mt = track
    free = mt.with_(support=FreeRail(sleeper_spacing=sup.sleeper_spacing),
                    dampers=tuple(d for d in mt.dampers if not getattr(d, "per_bay", False)))
    return free, mt.support, mt


def bay_damper_stiffness(mt: Track, omega, *, damped: bool = True, position: str = "support"):
    """Point stiffness of the per-bay rail dampers at ``position`` (``support`` or
    ``midspan``) of a bay, (n_freq, n, n), N/m: d K_d(w) (:mod:`railmodel.dampers`,
    layout per_bay), or None without any there."""
    bay = [dm for dm in mt.dampers if getattr(dm, "per_bay", False)
           and getattr(dm, "bay_position", "support") == position]
    if not bay:
        return None
    d = mt.support.sleeper_spacing
    return sum(dm.foundation(mt.dofs, omega, damped=damped) for dm in bay) * d


def _star_double(r, t):
    """Two identical mirror-symmetric two-ports (r11 = r22 = r, t12 = t21 = t) in a row."""
    n = r.shape[-1]
    At = np.linalg.solve(np.eye(n)[None] - r @ r, np.concatenate([r, t], axis=2))
    tA = t @ At
    return r + tA[:, :, :n] @ t, tA[:, :, n:]


def _star(a, b):
    """Redheffer star product of two two-ports (r_left, t_right, t_left, r_right), (nf, n, n)
    each: a on the left, b on the right; t_right carries waves rightwards."""
    ra, ta, ta_, ra_ = a
    rb, tb, tb_, rb_ = b
    n = ra.shape[-1]
    eye = np.eye(n)[None]
    fwd = np.linalg.solve(eye - ra_ @ rb, ta)  # (I - ra' rb)^-1 ta
    bwd = np.linalg.solve(eye - rb @ ra_, tb_)  # (I - rb ra')^-1 tb'
    return ra + ta_ @ rb @ fwd, tb @ fwd, ta_ @ bwd, rb_ + tb @ ra_ @ bwd


def _double_chain(r_all, t):
    """Chain reflection of identical mirror-symmetric cells (r, t) by doubling; also the
    steps used (more than MAX_DOUBLINGS: not converged). Frequencies leave the iteration
    as soon as their reflection has converged."""
    live = np.arange(r_all.shape[0])
    r = r_all
    steps = 0
    while live.size and steps <= MAX_DOUBLINGS:
        steps += 1
        n_r, t = _star_double(r, t)
        change = np.max(np.abs(n_r - r), axis=(1, 2))
        scale = np.maximum(np.max(np.abs(n_r), axis=(1, 2)), 1.0)
        r_all[live] = n_r
        keep = change > _TOL * scale
        live, r, t = live[keep], n_r[keep], t[keep]
    return r_all, steps


def _reflection(rho, tau, Q):
    """X = Q R Q of the semi-infinite chain by doubling; also the steps used
    (more than MAX_DOUBLINGS: not converged).

    The cell is the symmetric [half bay, support, half bay] (r = Qh rho Qh,
    t = Qh tau Qh, Qh = Q^(1/2)), whose chain reflection at mid-bay is
    Qh R Qh; so X = Qh (Qh R Qh) Qh needs no division by a small Qh.
    """
    Qh = np.sqrt(Q)
    r_all = Qh[:, :, None] * rho * Qh[:, None, :]
    t = Qh[:, :, None] * tau * Qh[:, None, :]
    r_all, steps = _double_chain(r_all, t)
    return Qh[:, :, None] * r_all * Qh[:, None, :], steps


def _midspan_cell(rho, tau, Qh, half):
    """Symmetric cell [damper/2, half bay, support, half bay, damper/2] as (r, t): the
    support's (rho, tau) between the half bays Qh (the true exp(-i xi d/2)) and the
    half damper's scattering ``half`` = (rho_h, tau_h) at both ends."""
    core = (Qh[:, :, None] * rho * Qh[:, None, :], Qh[:, :, None] * tau * Qh[:, None, :])
    core = (core[0], core[1], core[1], core[0])
    h = (half[0], half[1], half[1], half[0])
    r, t, _, _ = _star(_star(h, core), h)
    return r, t


@dataclass(frozen=True)
class BlochSolution:
    """Free waves, support scattering and Bloch waves of a periodic track (frequency-first).

    ``E`` (nf, n, n) wave amplitudes per unit centroid load; ``Q`` (nf, n)
    free-wave propagation over one bay; ``tau``, ``rho`` (nf, n, n) support
    transmission/reflection; ``R`` the semi-infinite chain's reflection,
    ``N`` its transmission into the next bay and ``T = N Q`` the bay-to-bay
    map of the positive-going amplitudes; ``lam`` (nf, n) Bloch propagation
    constants exp(-i k d) (|lam| < 1), ``vectors`` (nf, n, n) their
    positive-going free-wave amplitudes at the start of a bay (columns),
    ordered like ``labels`` (the free-wave labels); ``K`` (nf, n, n) the
    stiffness of one support at the centroid (N/m, per support).

    ``mid``: the mid-span dampers' scatterer (:class:`MidspanScatterer`) or None;
    with it a bay holds two pieces of free rail (``pieces`` = 2, ``piece_length``
    d/2) and ``R``, ``N`` are those of the chain from a support.
    """

    frequency: np.ndarray
    spacing: float
    free: WaveSet = field(repr=False)
    K: np.ndarray = field(repr=False)
    E: np.ndarray = field(repr=False)
    Q: np.ndarray = field(repr=False)
    tau: np.ndarray = field(repr=False)
    rho: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)
    N: np.ndarray = field(repr=False)
    lam: np.ndarray = field(repr=False)
    vectors: np.ndarray = field(repr=False)
    doublings: int = 0
    track: Track = field(repr=False, compare=False, default=None)
    mid: "MidspanScatterer" = field(repr=False, compare=False, default=None)

    @property
    def pieces(self) -> int:
        """Pieces of free rail per bay: 1, or 2 with a mid-span damper."""
        return 1 if self.mid is None else 2

    @property
    def piece_length(self) -> float:
        return self.spacing / self.pieces

    @property
    def Qp(self) -> np.ndarray:
        """Free-wave propagation over one piece, (nf, n)."""
        return self.Q if self.mid is None else self.mid.Qh

    def reflection(self, j: int) -> np.ndarray:
        """Reflection of the semi-infinite chain from the scatterer at x = j h onwards."""
        return self.R if j % self.pieces == 0 else self.mid.R

    def transmission(self, j: int) -> np.ndarray:
        """Waves leaving the scatterer at x = j h into the next piece per wave arriving."""
        return self.N if j % self.pieces == 0 else self.mid.N

    def piece_maps(self):
        """[(right_j, left_j)] per piece j of a bay and the bay map T, (nf, n, n) each:
        a piece's positive-going (at its start) and negative-going (at its end) amplitudes
        per positive-going amplitude a+ leaving the bay's first support, right-decaying."""
        Qp = self.Qp
        n = Qp.shape[1]
        right = np.broadcast_to(np.eye(n, dtype=complex), self.R.shape)
        out = []
        for j in range(self.pieces):
            out.append((right, (self.reflection(j + 1) * Qp[:, None, :]) @ right))
            right = (self.transmission(j + 1) * Qp[:, None, :]) @ right
        return out, right

    @property
    def labels(self) -> tuple[str, ...]:
        return self.free.labels

    @property
    def dofs(self) -> tuple[int, ...]:
        return self.free.dofs

    @property
    def signature(self) -> np.ndarray:
        return self.free.track.beam.signature

    @property
    def omega(self) -> np.ndarray:
        return 2 * np.pi * self.frequency

    @property
    def T(self) -> np.ndarray:
        if self.mid is None:
            return self.N * self.Q[:, None, :]
        return self.piece_maps()[1]

    def _arrival(self) -> np.ndarray:
        """Positive-going waves arriving at the bay's end support per a+ at its start."""
        Qh = self.mid.Qh
        return Qh[:, :, None] * self.mid.N * Qh[:, None, :]

    @property
    def wavenumber(self) -> np.ndarray:
        """Bloch wavenumber k (nf, n), rad/m: Re k in [-pi/d, pi/d), Im k < 0."""
        lam = np.where(np.abs(self.lam) < 1e-300, 1e-300, self.lam)
        return 1j * np.log(lam) / self.spacing

    @property
    def decay_rate(self) -> np.ndarray:
        """Decay rate of each Bloch wave, -20 log10 |lambda| / d, dB/m (nf, n)."""
        a = np.maximum(np.abs(self.lam), 1e-300)
        return -20.0 * np.log10(a) / self.spacing

    @property
    def cos_kd(self) -> np.ndarray:
        """(lambda + 1/lambda)/2 = cos(k d): real in (-1, 1) in an undamped pass band."""
        lam = np.where(np.abs(self.lam) < 1e-300, 1e-300, self.lam)
        return 0.5 * (lam + 1.0 / lam)

    def unfolded_wavenumber(self) -> np.ndarray:
        """Re k + 2 pi m / d nearest to +-Re xi of each Bloch wave's free wave, rad/m."""
        d = self.spacing
        k = self.wavenumber.real
        ap = np.abs(self.vectors) ** 2
        am = np.abs(self.minus_amplitudes(self.vectors)) ** 2
        sign = np.where(ap.sum(axis=1) >= am.sum(axis=1), 1.0, -1.0)
        target = sign * self.free.xi.real
        m = np.round((target - k) * d / (2 * np.pi))
        return k + 2 * np.pi * m / d

    def minus_amplitudes(self, a_plus: np.ndarray) -> np.ndarray:
        """Negative-going amplitudes R Q a+ of a bay with positive-going a+ ((nf, n, ...))."""
        RQ = self.R * self.Q[:, None, :] if self.mid is None else self.R @ self._arrival()
        return np.einsum("fij,fj...->fi...", RQ, a_plus)

    def _piece_field(self, right, left, s, length):
        xi = self.free.xi
        ep = np.exp(-1j * xi[:, None, :] * s[None, :, None])  # (nf, ns, n)
        em = np.exp(-1j * xi[:, None, :] * (length - s)[None, :, None])
        phi = self.free.psi
        sphi = self.signature[None, :, None] * phi
        return (np.einsum("fdw,fsw,fw...->fds...", phi, ep, right)
                + np.einsum("fdw,fsw,fw...->fds...", sphi, em, left))

    def bay_field(self, a_plus: np.ndarray, a_minus: np.ndarray, s) -> np.ndarray:
        """Centroid DOFs (nf, n_dof, n_s, ...) at local positions s (m) of a bay whose
        supports send a_plus (from x = 0, rightwards) and a_minus (from x = d) into it;
        with a mid-span damper the waves leaving it follow from its scattering."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if self.mid is None:
            return self._piece_field(a_plus, a_minus, s, self.spacing)
        h = self.piece_length
        Qh = self.mid.Qh
        mv = "fij,fj...->fi..."
        qa = Qh.reshape(Qh.shape + (1,) * (a_plus.ndim - 2)) * a_plus
        qb = Qh.reshape(Qh.shape + (1,) * (a_minus.ndim - 2)) * a_minus
        c_plus = np.einsum(mv, self.mid.tau, qa) + np.einsum(mv, self.mid.rho, qb)
        c_minus = np.einsum(mv, self.mid.rho, qa) + np.einsum(mv, self.mid.tau, qb)
        left = self._piece_field(a_plus, c_minus, s, h)
        right = self._piece_field(c_plus, a_minus, s - h, h)
        shape = (1, 1, s.size) + (1,) * (left.ndim - 3)
        return np.where((s <= h).reshape(shape), left, right)

    def wave_field(self, s) -> np.ndarray:
        """Bloch waves' centroid DOFs at local positions s of bay 0, (nf, n_dof, n_s, n_wave)."""
        v = self.vectors
        return self.bay_field(v, self.minus_amplitudes(v), s)


@dataclass(frozen=True)
class MidspanScatterer:
    """Mid-span dampers of a bay as a point scatterer (frequency-first, (nf, n, n)).

    ``K`` = d K_d(w) at the centroid (N/m, per bay), ``rho``/``tau`` its
    scattering, ``R`` the reflection of the semi-infinite chain from a damper
    onwards, ``N`` its transmission into the next half bay, ``Qh`` (nf, n)
    = exp(-i xi d/2) the free-wave propagation over a half bay.
    """

    K: np.ndarray = field(repr=False)
    rho: np.ndarray = field(repr=False)
    tau: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)
    N: np.ndarray = field(repr=False)
    Qh: np.ndarray = field(repr=False)


def _support_scattering(free: WaveSet, K: np.ndarray):
    sig = free.track.beam.signature
    phi = free.psi
    b = free.track.beam
    psl = free.psi_left
    den = (-1j * np.einsum("fnd,fdn->fn", psl, b.K1 @ phi)
           - 2 * free.xi * np.einsum("fnd,fdn->fn", psl, b.K2 @ phi))  # eq. 5.4
    E = -1j * psl / den[:, :, None]
    n = phi.shape[1]
    eye = np.eye(n)[None]
    G0 = phi @ E
    KW = K @ np.linalg.inv(eye + G0 @ K)  # K (I + G0 K)^-1 = (I + K G0)^-1 K
    EKW = E @ KW
    tau = eye - EKW @ phi
    rho = -EKW @ (sig[None, :, None] * phi)
    return E, tau, rho


def _assign_labels(sol_free: WaveSet, vectors, minus):
    """Column order of the Bloch waves following the free-wave labels (energy share).

    Greedy one-to-one assignment, vectorised over frequency: the largest
    remaining share (free wave, Bloch wave) is paired first.
    """
    M = np.real(np.diag(sol_free.track.beam.M))
    wgt = np.einsum("d,fdw->fw", M, np.abs(sol_free.psi) ** 2)  # kinetic weight of a free wave
    share = (np.abs(vectors) ** 2 + np.abs(minus) ** 2) * wgt[:, :, None]  # (nf, wave, bloch)
    share = share / np.maximum(share.sum(axis=1, keepdims=True), 1e-300)
    nf, n, _ = share.shape
    order = np.empty((nf, n), dtype=int)
    ar = np.arange(nf)
    work = share.copy()
    for _ in range(n):
        flat = np.argmax(work.reshape(nf, -1), axis=1)
        row, col = np.divmod(flat, n)
        order[ar, row] = col
        work[ar, row, :] = -1.0
        work[ar, :, col] = -1.0
    return order


def solve_bloch(track: Track, frequency, model: str = "coupled", *, damped: bool = True,
                rail_loss_factor: float | None = None) -> BlochSolution:
    """Bloch solution of a periodic ``track`` at ``frequency`` (Hz, increasing, > 0).

    ``damped=False`` takes the supports undamped; ``rail_loss_factor``
    overrides the rail's (both used by the stop-band analysis). Memoised on
    the inputs.
    """
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    key = (track, model, damped, rail_loss_factor, f.tobytes())
    hit = _MEMO.get(key)
    if hit is None:
        hit = _solve(track, f, model, damped, rail_loss_factor)
        _MEMO[key] = hit
        while len(_MEMO) > 16:
            _MEMO.pop(next(iter(_MEMO)))
    return hit


_MEMO: dict = {}


def _scattering(track, f, model, damped, rail_loss_factor):
    """Free waves, support stiffness and scattering of one support, free-wave bay propagation."""
    free_track, support, mt = periodic_parts(track, model)
    if rail_loss_factor is not None:
        free_track = free_track.with_(rail_loss_factor=rail_loss_factor)
    free = solve_waves(free_track, f)
    omega = free.omega
    K = support.support_stiffness(mt.section, mt.dofs, omega, mt.e_y, damped=damped)
    Kd = bay_damper_stiffness(mt, omega, damped=damped)
    if Kd is not None:  # one absorber per bay at the supports: a point stiffness there
        K = K + Kd
    E, tau, rho = _support_scattering(free, K)
    Q = np.exp(-1j * free.xi * support.sleeper_spacing)
    Km = bay_damper_stiffness(mt, omega, damped=damped, position="midspan")
    mid = None
    if Km is not None:  # one absorber per bay at mid-span: a point scatterer of its own
        _, tau_m, rho_m = _support_scattering(free, Km)
        _, tau_h, rho_h = _support_scattering(free, 0.5 * Km)  # half of it, for the cell
        mid = (Km, rho_m, tau_m, rho_h, tau_h, np.exp(-0.5j * free.xi * support.sleeper_spacing))
    return free, free_track, support, mt, K, E, tau, rho, Q, mid


def _cell(tau, rho, Q, mid):
    """The period's symmetric cell (r, t): [half bay, support, half bay], or with a
    mid-span damper [damper/2, half bay, support, half bay, damper/2]."""
    if mid is None:
        Qh = np.sqrt(Q)
        return Qh[:, :, None] * rho * Qh[:, None, :], Qh[:, :, None] * tau * Qh[:, None, :]
    _, _, _, rho_h, tau_h, Qh = mid
    return _midspan_cell(rho, tau, Qh, (rho_h, tau_h))


def cell_cos_kd(track, frequency, model: str = "coupled", *, damped: bool = True,
                rail_loss_factor: float | None = None, shift=1.0) -> np.ndarray:
    """cos(k d) of the Bloch waves (nf, n), unordered, without the semi-infinite chain.

    The symmetric cell [half bay, support, half bay] (r = Qh rho Qh, t = Qh tau Qh;
    with a mid-span damper [damper/2, half bay, support, half bay, damper/2]) maps
    the waves a (rightwards) and b (leftwards) at one mid-bay plane to the next;
    a Bloch wave a' = lam a, b' = lam b solves the pencil A v = lam B v,

        A = [[t, 0], [r, -I]],   B = [[I, -r], [0, -t]],

    every entry bounded (no t^-1, which strongly evanescent free waves make huge),
    with the 2n eigenvalues lam, 1/lam. It is solved shifted and inverted,
    (A - s B)^-1 B w = w / (lam - s), as one batched eigenproblem: accurate for
    the waves near the ``shift`` s (scalar or one per frequency; +-1 for the
    band edges at k d = 0 / pi), an evanescent pair giving lam near 0 and
    infinity. The n of modulus <= 1 give cos(k d) = (lam + 1/lam) / 2.
    """
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    *_, tau, rho, Q, mid = _scattering(track, f, model, damped, rail_loss_factor)
    r, t = _cell(tau, rho, Q, mid)
    nf, n = Q.shape
    eye = np.broadcast_to(np.eye(n), (nf, n, n))
    A = np.zeros((nf, 2 * n, 2 * n), dtype=complex)
    B = np.zeros_like(A)
    A[:, :n, :n], A[:, n:, :n], A[:, n:, n:] = t, r, -eye
    B[:, :n, :n], B[:, :n, n:], B[:, n:, n:] = eye, -r, -t
    sh = np.broadcast_to(np.asarray(shift, dtype=float), (nf,))[:, None, None]
    theta = np.linalg.eigvals(np.linalg.solve(A - sh * B, B))  # 1 / (lam - s)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = sh[:, :, 0] + 1.0 / theta
    lam = np.where(np.isfinite(lam), lam, np.inf)
    keep = np.argsort(np.abs(lam), axis=1)[:, :n]
    lam = np.take_along_axis(lam, keep, axis=1)
    lam = np.where(np.abs(lam) < 1e-300, 1e-300, lam)
    return 0.5 * (lam + 1.0 / lam)


def _solve(track, f, model, damped, rail_loss_factor):
    free, free_track, support, mt, K, E, tau, rho, Q, mid = _scattering(
        track, f, model, damped, rail_loss_factor)
    if mid is None:
        X, steps = _reflection(rho, tau, Q)
    else:
        Km, rho_m, tau_m, rho_h, tau_h, Qh = mid
        r, t = _midspan_cell(rho, tau, Qh, (rho_h, tau_h))
        Rc, steps = _double_chain(r, t)  # the chain from half a damper onwards
        eye = np.eye(Q.shape[1])[None]
        R_m = rho_h + tau_h @ Rc @ np.linalg.solve(eye - rho_h @ Rc, tau_h)  # + the other half
        X = Qh[:, :, None] * R_m * Qh[:, None, :]
    if steps > MAX_DOUBLINGS:
        raise InputError("rail.loss_factor", free_track.rail_loss_factor,
                         "> 0, or damped supports: the response of an undamped infinite "
                         "periodic track in a pass band is not defined")
    eye = np.eye(Q.shape[1])[None]
    N = np.linalg.solve(eye - rho @ X, tau)
    R = rho + tau @ X @ N  # the fixed point R = rho + tau X (I - rho X)^-1 tau
    if mid is None:
        scat, T, RA = None, N * Q[:, None, :], R * Q[:, None, :]
    else:
        Xm = Qh[:, :, None] * R * Qh[:, None, :]  # from a damper: the chain beyond the support
        N_m = np.linalg.solve(eye - rho_m @ Xm, tau_m)
        scat = MidspanScatterer(K=Km, rho=rho_m, tau=tau_m, R=R_m, N=N_m, Qh=Qh)
        A = Qh[:, :, None] * N_m * Qh[:, None, :]  # a+ at a bay's start -> arriving at its end
        T, RA = N @ A, R @ A
    lam, V = np.linalg.eig(T)
    minus = np.einsum("fij,fjb->fib", RA, V)
    order = _assign_labels(free, V, minus)
    lam = np.take_along_axis(lam, order, axis=1)
    V = np.take_along_axis(V, order[:, None, :], axis=2)
    return BlochSolution(frequency=free.frequency, spacing=support.sleeper_spacing, free=free,
                         K=K, E=E, Q=Q, tau=tau, rho=rho, R=R, N=N, lam=lam, vectors=V,
                         doublings=steps, track=mt, mid=scat)
