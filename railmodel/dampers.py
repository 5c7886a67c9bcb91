"""Rail dampers: tuned mass-spring-dashpot absorbers, continuous along the rail or one per bay.

Each tuned mass m (kg per metre of rail) hangs on a spring k (1 + i eta) per
metre, tuned to f_t (k = m (2 pi f_t)^2), in one direction at a point (y, z)
of the cross-section. Eliminating the mass's own motion w from
-w^2 m w = -k*(w - u_p) gives the force it puts on the rail point, F = -k_d u_p,
with the frequency-dependent point stiffness per metre

    k_d(w) = -w^2 m k* / (k* - w^2 m),      k* = k (1 + i eta)

(a mass -w^2 m well below tuning, a spring k* well above, the absorber
resonance between). It acts at the centroid through the rigid point map of
eqs 2.194-2.200 (:func:`railmodel.beam.point_map`, the map the support and
the load points use): K_d = k_d t^T t with t the map's row of the damper's
direction, added to the rail's foundation (:meth:`railmodel.track.Track.foundation`),
so dispersion, mobility, decay and rolling noise all see it. ``both``
directions: the mass moves vertically and laterally on the same spring (one
absorber per direction, same m, f_t, eta). A damper holds several tuned
masses (a multi-frequency damper); a track holds any number of dampers.
Passivity: Im k_d >= 0 for eta >= 0 (the absorber only dissipates).

**Tuning**: ``damper.frequency`` f_t, or ``damper.stiffness`` k (N/m per metre of
rail, N/m^2) instead: then f_t = sqrt(k / m) / (2 pi). Given both, they must
agree (relative ``TUNING_RTOL``) unless the frequency is at its default.

**Layout** (``damper.layout``): ``continuous`` (the masses spread along the rail,
per metre) or ``per_bay`` on periodic track (``support.layout = periodic``): one
point absorber per sleeper bay (at the damper point's (y, z)), of mass m d
(d = sleeper spacing; ``damper.mass`` stays the mass per metre, so switching
layout keeps the added mass) and stiffness k d, i.e. the frequency-dependent
point stiffness d K_d(w). ``damper.bay_position`` says where in the bay:
``midspan`` (default: rail dampers are clamped to the rail in the crib, halfway
between the sleepers, x = (n + 1/2) d) or ``support`` (at the support
cross-section x = n d, added to the support's stiffness). Both keep the track
mirror-symmetric about every support and every mid-span. In the Bloch transfer
(:mod:`railmodel.periodic.bloch`) the support absorber is part of the support's
point scatterer; the mid-span absorber is a point scatterer of its own between
two half bays of free rail (the bay is [free rail d/2, absorber, free rail d/2]),
so every consumer of the bay field (forced response, wave shapes, virtual EN
15461, energy, rolling noise) sees it. The free waves carry only the continuous
dampers.

Keys (``damper.*``, group ``dampers``, off by default: ``damper.mass = 0``):
one damper at ``damper.point`` in ``damper.direction`` with up to two tuned
masses (``damper.mass/frequency/loss_factor`` and ``..._2``). ``web`` is the
centroid height on the centreline (the resultant of a symmetric pair of
absorbers clamped to both sides of the web), ``foot`` the foot underside.
The classical Timoshenko model carries the dampers too (they act on its
u_y / u_z); their own radiation is neglected in the noise chain. Cut-on
frequencies of single-layer track with dampers are the self-consistent roots
(:func:`railmodel.waves.self_consistent_cut_on`: the added mass lowers them);
two-layer track keeps its own cut-on analysis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .beam import UY, UZ, point_map
from .errors import InputError, check_choice, check_nonnegative, check_range

__all__ = ["TunedMass", "RailDamper", "DIRECTIONS", "LAYOUTS", "BAY_POSITIONS",
           "MAX_TUNING_HZ", "TUNING_RTOL", "TUNING_RANGE_HZ", "damper_point", "damper_from_config",
           "tuning_frequency"]

DIRECTIONS = ("vertical", "lateral", "both")
#: damper.layout: spread along the rail, or one point absorber per bay (periodic track)
LAYOUTS = ("continuous", "per_bay")
#: damper.bay_position: where the per-bay absorber sits (mid-span of the crib, or at a support)
BAY_POSITIONS = ("midspan", "support")
#: tuning frequencies offered by damper.frequency(_2), Hz (and reached by damper.stiffness)
TUNING_RANGE_HZ = (100.0, 5000.0)
#: relative difference allowed between damper.frequency and the one damper.stiffness gives
TUNING_RTOL = 1e-6
#: damper.frequency's defaults (a frequency left at its default yields to damper.stiffness)
_DEFAULT_FREQUENCY = {"": 1000.0, "_2": 2000.0}
#: highest tuning frequency accepted (the model's analysis range ends at 20 kHz)
MAX_TUNING_HZ = 20000.0
_ROWS = {"vertical": (UY,), "lateral": (UZ,), "both": (UY, UZ)}


@dataclass(frozen=True)
class TunedMass:
    """One absorber: mass (kg per metre of rail), tuning frequency (Hz), loss factor."""

    mass: float
    frequency: float
    loss_factor: float = 0.3
    suffix: str = ""  # key suffix named in errors ("" or "_2")

    def __post_init__(self):
        check_nonnegative(f"damper.mass{self.suffix}", self.mass)
        check_range(f"damper.frequency{self.suffix}", self.frequency, 0.0, MAX_TUNING_HZ,
                    low_open=True)
        check_range(f"damper.loss_factor{self.suffix}", self.loss_factor, 0.0, 5.0)

    def stiffness(self, omega, *, damped: bool = True) -> np.ndarray:
        """k_d(w) per metre (N/m^2), (n_freq,) complex."""
        w2 = np.atleast_1d(np.asarray(omega, dtype=float)) ** 2
        k = self.mass * (2 * np.pi * self.frequency) ** 2 * (
            1 + (1j * self.loss_factor if damped else 0.0))
        return -w2 * self.mass * k / (k - w2 * self.mass)


@dataclass(frozen=True)
class RailDamper:
    """Tuned masses acting at (y, z) of the section in ``direction``, per metre.

    ``layout`` ``per_bay``: the same per-metre values lumped into one absorber per
    bay (periodic track only; :meth:`foundation` is then the smeared equivalent,
    times the sleeper spacing the point absorber's stiffness), at ``bay_position``
    ``midspan`` (x = (n + 1/2) d) or ``support`` (x = n d); continuous dampers
    ignore ``bay_position``."""

    masses: tuple
    direction: str = "vertical"
    y: float = 0.0
    z: float = 0.0
    layout: str = "continuous"
    bay_position: str = "midspan"

    def __post_init__(self):
        check_choice("damper.direction", self.direction, DIRECTIONS)
        check_choice("damper.layout", self.layout, LAYOUTS)
        check_choice("damper.bay_position", self.bay_position, BAY_POSITIONS)
        if not isinstance(self.masses, tuple) or not all(
                isinstance(m, TunedMass) for m in self.masses):
            raise InputError("damper.mass", self.masses, "a tuple of TunedMass")
        for name, v in (("y", self.y), ("z", self.z)):
            check_range(f"damper.point.{name}", v, -0.5, 0.5)

    @property
    def per_bay(self) -> bool:
        """True for one point absorber per bay (periodic track), False for continuous."""
        return self.layout == "per_bay"

    @property
    def at_midspan(self) -> bool:
        """True for one point absorber per bay at mid-span (between the supports)."""
        return self.per_bay and self.bay_position == "midspan"

    @property
    def active(self) -> bool:
        """True when a tuned mass is non-zero (a zero-mass damper changes nothing)."""
        return any(m.mass > 0 for m in self.masses)

    def stiffness(self, omega, *, damped: bool = True) -> np.ndarray:
        """Sum of the tuned masses' k_d(w) per direction, (n_freq,) complex."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        k = np.zeros(omega.shape, dtype=complex)
        for m in self.masses:
            if m.mass > 0:
                k = k + m.stiffness(omega, damped=damped)
        return k

    def foundation(self, dofs, omega, *, damped: bool = True) -> np.ndarray:
        """K_d(w) at the centroid, (n_freq, n, n): sum over directions of k_d t^T t."""
        P = point_map(self.y, self.z, dofs)
        kd = self.stiffness(omega, damped=damped)
        tt = sum(np.outer(P[r], P[r]) for r in _ROWS[self.direction])
        return kd[:, None, None] * tt[None]


def damper_point(section, text: str) -> tuple[float, float]:
    """(y, z) of ``damper.point``: web, foot, a named load point or y=..,z=.. (m)."""
    from .response import parse_point

    if not isinstance(text, str):
        raise InputError("damper.point", text, "web, foot, centroid, ... or y=..,z=..")
    if text.strip() == "web":
        return 0.0, 0.0
    p = parse_point(section, "y@" + text.strip(), "damper.point")
    return p.y, p.z


def tuning_frequency(mass: float, frequency: float, stiffness: float | None,
                     suffix: str = "") -> float:
    """f_t of one tuned mass: ``frequency``, or from ``stiffness`` (N/m^2) and ``mass``
    (kg/m) when given; InputError naming damper.stiffness when they contradict or the
    frequency falls outside TUNING_RANGE_HZ (damper.frequency's range)."""
    if stiffness is None or not mass > 0:
        return frequency
    name = f"damper.stiffness{suffix}"
    if isinstance(stiffness, bool) or not isinstance(stiffness, (int, float)) \
            or not math.isfinite(stiffness) or stiffness <= 0:
        raise InputError(name, stiffness, "a stiffness > 0 in N/m per metre of rail (N/m^2)")
    f = math.sqrt(stiffness / mass) / (2 * math.pi)
    lo, hi = TUNING_RANGE_HZ
    if not lo <= f <= hi:
        raise InputError(name, stiffness, f"a stiffness tuning damper.mass{suffix} = {mass:g} "
                         f"kg/m within [{lo:g}, {hi:g}] Hz (gives {f:.6g} Hz)")
    default = _DEFAULT_FREQUENCY.get(suffix)
    if frequency != default and abs(f - frequency) > TUNING_RTOL * frequency:
        raise InputError(name, stiffness, f"one of damper.stiffness{suffix} and "
                         f"damper.frequency{suffix}: k = {stiffness:g} N/m^2 with m = {mass:g} "
                         f"kg/m tunes to {f:.6g} Hz, damper.frequency{suffix} says "
                         f"{frequency:g} Hz")
    return f


def damper_from_config(get, section, periodic: bool = False) -> RailDamper | None:
    """The configured damper, or None when every tuned mass is zero (no damper).

    ``periodic``: the track sits on periodic supports (``per_bay`` needs them)."""
    masses = []
    for suffix in ("", "_2"):
        mass = get(f"damper.mass{suffix}")
        f = tuning_frequency(mass, get(f"damper.frequency{suffix}"),
                             get(f"damper.stiffness{suffix}"), suffix)
        m = TunedMass(mass=mass, frequency=f, loss_factor=get(f"damper.loss_factor{suffix}"),
                      suffix=suffix)
        if m.mass > 0:
            masses.append(m)
    direction = check_choice("damper.direction", get("damper.direction"), DIRECTIONS)
    layout = check_choice("damper.layout", get("damper.layout"), LAYOUTS)
    position = check_choice("damper.bay_position", get("damper.bay_position"), BAY_POSITIONS)
    y, z = damper_point(section, get("damper.point"))
    if not masses:  # no damper: its layout does not matter
        return None
    if layout == "per_bay" and not periodic:
        raise InputError("damper.layout", layout, "continuous unless support.layout = periodic "
                         "(one absorber per bay needs the bays)")
    return RailDamper(masses=tuple(masses), direction=direction, y=y, z=z, layout=layout,
                      bay_position=position)


def _register():
    from .config import Key, register_key, register_track_hook

    g = dict(group="dampers")
    keys = [
        (Key("damper.mass", "float", "kg/m", "tuned mass per metre of rail (0: no damper)",
             low=0.0, high=20.0, source="absorbers of a few kg/m (Thompson, Railway Noise "
             "and Vibration, 2009, Section 7.6)", **g), 0.0),
        (Key("damper.frequency", "float", "Hz", "tuning frequency of the mass",
             low=TUNING_RANGE_HZ[0], high=TUNING_RANGE_HZ[1], log=True,
             source="tuned near the pinned-pinned/decay "
             "range, 500-2000 Hz", **g), 1000.0),
        (Key("damper.loss_factor", "float", "-", "loss factor of the damper's elastomer",
             low=0.0, high=1.0, source="0.2-0.4 for absorber elastomers", **g), 0.3),
        (Key("damper.mass_2", "float", "kg/m", "second tuned mass per metre (multi-frequency "
             "damper; 0: none)", low=0.0, high=20.0, source="multi-frequency dampers", **g), 0.0),
        (Key("damper.frequency_2", "float", "Hz", "tuning frequency of the second mass",
             low=TUNING_RANGE_HZ[0], high=TUNING_RANGE_HZ[1], log=True,
             source="multi-frequency dampers", **g), 2000.0),
        (Key("damper.loss_factor_2", "float", "-", "loss factor of the second mass",
             low=0.0, high=1.0, source="0.2-0.4", **g), 0.3),
        (Key("damper.stiffness", "float?", "N/m^2", "spring of the tuned mass per metre of "
             "rail, instead of damper.frequency (none: use the frequency)", low=1e5, high=2e10,
             log=True, source="k = m (2 pi f_t)^2", **g), None),
        (Key("damper.stiffness_2", "float?", "N/m^2", "spring of the second tuned mass per "
             "metre, instead of damper.frequency_2 (none: use the frequency)", low=1e5,
             high=2e10, log=True, source="k = m (2 pi f_t)^2", **g), None),
        (Key("damper.layout", "str", "-", "continuous along the rail, or per_bay: one absorber "
             "per sleeper bay, at damper.bay_position (support.layout = periodic)", choices=LAYOUTS,
             applies_to=("single", "bibloc", "monobloc"), source="issue 12", **g),
         "continuous"),
        (Key("damper.bay_position", "str", "-", "where the per_bay absorber sits in the bay: "
             "midspan (between the sleepers, where rail dampers are clamped) or support (at the "
             "sleeper cross-section)", choices=BAY_POSITIONS,
             applies_to=("single", "bibloc", "monobloc"), source="issue 12",
             relevant_when=(("damper.layout", ("per_bay",)),), **g), "midspan"),
        (Key("damper.direction", "str", "-", "direction the masses move in", choices=DIRECTIONS,
             source="vertical, lateral or both", **g), "both"),
        (Key("damper.point", "str", "-", "where the damper acts: web (centroid height), foot, "
             "centroid, a load point or y=..,z=.. (m, y down)", choices=("web", "foot"),
             source="cross-section point", **g), "web"),
    ]
    for key, default in keys:
        register_key(key, default=default)

    def hook(get, track):
        periodic = getattr(track.support, "layout", "continuous") == "periodic"
        d = damper_from_config(get, track.section, periodic)
        return track if d is None else track.with_(dampers=track.dampers + (d,))

    register_track_hook(hook)


_register()
