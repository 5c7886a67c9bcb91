"""Rail pads beyond a constant stiffness: frequency, temperature and preload laws.

**Frequency law** (``pad.frequency_law``): a factor phi(f) multiplying every pad
stiffness k (1 + i eta) (axial, vertical, lateral and the rotational terms
derived from them), so the pad is the *master curve* phi at the reference
temperature:

* ``constant``: phi = 1 (default; the pad is exactly today's constant pad);
* a table ``f:factor,f:factor,...`` read by the ballast's parser
  (:func:`railmodel.twolayer._parse_law`, :func:`railmodel.ballast.ballast_factor`):
  interpolated in log-frequency, held constant outside;
* ``zener``: the fractional-derivative Zener (standard linear solid) law
  phi(w) = (1 + r (i w tau)^alpha) / (1 + (i w tau)^alpha), tau = 1 / (2 pi f_c):
  phi = 1 (pad.k) at rest, r at high frequency, with its own loss peak near f_c
  (Bagley & Torvik 1983; used for rail pads by Fenander 1997). Undamped
  analyses take Re(phi).

**Temperature law** (time-temperature superposition): at temperature T the
pad is the master curve at the reduced frequency a_T f,
phi_T(f) = phi(a_T f), with the shift factor

* ``wlf`` (Williams, Landel & Ferry 1955):
  log10 a_T = -C1 (T - T_ref) / (C2 + T - T_ref); defaults C1 = 8.86,
  C2 = 101.6 K, the "universal" constants for T_ref about T_g + 50 K;
* ``arrhenius``: log10 a_T = E_a / (ln(10) R) (1 / T - 1 / T_ref) (kelvin).

Colder (T < T_ref) gives a_T > 1: the pad behaves as at a higher frequency,
stiffer for a rising master curve. Stated validity (both laws):
|T - T_ref| <= 50 K (WLF's universal constants hold from T_g to about
T_g + 100 K); outside it the input is refused. With a constant master curve the
temperature has no effect. At T = T_ref, a_T = 1 exactly.

**Preload law** (``pad.preload_law``, vertical stiffness): the tangent stiffness
at the preload P (``pad.preload``, N per pad) replaces ``pad.ky``:

* ``none`` (default): pad.ky;
* ``power:n``: load F ~ deflection^n, so k_t = pad.ky (P / P_ref)^(1 - 1/n),
  pad.ky being the tangent stiffness at ``pad.preload_ref``;
* a table ``deflection_m:load_N,...``: k_t = dF/dd of the monotone
  piecewise-cubic Hermite interpolant (Fritsch-Carlson, scipy's
  PchipInterpolator) at the deflection where F = P; at a table point with equal
  spacing on both sides this is the harmonic mean of the two chord slopes.

Cut-on frequencies of single-layer track on a frequency-dependent pad are the
self-consistent roots det(K0 + K_found(w) - w^2 M) = 0
(:func:`railmodel.waves.self_consistent_cut_on`); two-layer track uses the
pad's quasi-static factor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .ballast import _check_table, ballast_factor
from .errors import InputError, check_choice, check_positive, check_range

__all__ = ["PadLaw", "wlf_shift", "arrhenius_shift", "tangent_stiffness", "parse_preload_law",
           "TEMPERATURE_VALIDITY_K"]

FREQUENCY_LAWS = ("constant", "zener")
TEMPERATURE_LAWS = ("wlf", "arrhenius")
#: stated validity of the temperature laws: |T - T_ref| <= 50 K
TEMPERATURE_VALIDITY_K = 50.0
R_GAS = 8.314462618  # J/(mol K)
KELVIN = 273.15


def wlf_shift(temperature: float, reference: float, c1: float, c2: float) -> float:
    """WLF shift factor a_T (temperatures in degC or K, C2 in K)."""
    dt = temperature - reference
    return 10.0 ** (-c1 * dt / (c2 + dt))


def arrhenius_shift(temperature: float, reference: float, activation_energy: float) -> float:
    """Arrhenius shift factor a_T (temperatures in degC, E_a in J/mol)."""
    inv = 1.0 / (temperature + KELVIN) - 1.0 / (reference + KELVIN)
    return 10.0 ** (activation_energy / (math.log(10.0) * R_GAS) * inv)


@dataclass(frozen=True)
class PadLaw:
    """Frequency and temperature law of a pad (see the module docs); temperatures in degC."""

    frequency_law: object = "constant"
    zener_ratio: float = 3.0
    zener_alpha: float = 0.4
    zener_frequency: float = 2000.0
    temperature_law: str = "wlf"
    temperature: float = 20.0
    reference_temperature: float = 20.0
    wlf_c1: float = 8.86
    wlf_c2: float = 101.6
    activation_energy: float = 150e3

    def __post_init__(self):
        if isinstance(self.frequency_law, str):
            check_choice("pad.frequency_law", self.frequency_law, FREQUENCY_LAWS)
        else:
            object.__setattr__(self, "frequency_law",
                               _check_table(self.frequency_law, "pad.frequency_law"))
        check_range("pad.zener_ratio", self.zener_ratio, 1.0, 100.0)
        check_range("pad.zener_alpha", self.zener_alpha, 0.0, 1.0, low_open=True)
        check_range("pad.zener_frequency", self.zener_frequency, 0.0, 1e7, low_open=True)
        check_choice("pad.temperature_law", self.temperature_law, TEMPERATURE_LAWS)
        check_range("pad.reference_temperature", self.reference_temperature, -100.0, 200.0)
        check_range("pad.wlf_c1", self.wlf_c1, 0.0, 100.0, low_open=True)
        check_range("pad.wlf_c2", self.wlf_c2, TEMPERATURE_VALIDITY_K, 1000.0, low_open=True)
        check_range("pad.activation_energy", self.activation_energy, 0.0, 1e7, low_open=True)
        tr = self.reference_temperature
        lo, hi = tr - TEMPERATURE_VALIDITY_K, tr + TEMPERATURE_VALIDITY_K
        t = self.temperature
        if not isinstance(t, (int, float)) or isinstance(t, bool) or not lo <= t <= hi:
            raise InputError("pad.temperature", t, f"a temperature in [{lo:g}, {hi:g}] degC "
                             f"(validity of the {self.temperature_law} law: within "
                             f"{TEMPERATURE_VALIDITY_K:g} K of pad.reference_temperature)")

    @property
    def constant(self) -> bool:
        return isinstance(self.frequency_law, str) and self.frequency_law == "constant"

    @property
    def shift(self) -> float:
        """a_T at ``temperature`` (1 exactly at the reference temperature)."""
        if self.temperature == self.reference_temperature:
            return 1.0
        if self.temperature_law == "wlf":
            return wlf_shift(self.temperature, self.reference_temperature, self.wlf_c1,
                             self.wlf_c2)
        return arrhenius_shift(self.temperature, self.reference_temperature,
                               self.activation_energy)

    def master(self, frequency, *, damped: bool = True) -> np.ndarray:
        """Master-curve factor phi(f) at the reference temperature, (n_freq,)."""
        f = np.atleast_1d(np.asarray(frequency, dtype=float))
        law = self.frequency_law
        if isinstance(law, str) and law == "constant":
            return np.ones(f.shape, dtype=complex)
        if isinstance(law, str):  # zener
            s = (1j * f / self.zener_frequency) ** self.zener_alpha
            phi = (1 + self.zener_ratio * s) / (1 + s)
            return phi if damped else phi.real.astype(complex)
        return ballast_factor(f, law).astype(complex)

    def factor(self, omega, *, damped: bool = True) -> np.ndarray:
        """phi(a_T f) for angular frequencies ``omega``, (n_freq,) complex."""
        f = np.atleast_1d(np.asarray(omega, dtype=float)) / (2 * np.pi)
        return self.master(self.shift * f, damped=damped)

    def cut_on(self, track):
        from .waves import self_consistent_cut_on

        return self_consistent_cut_on(track)


# --- preload ----------------------------------------------------------------------------

def parse_preload_law(value):
    """'none', 'power:n' or 'deflection_m:load_N,...' -> 'none', ('power', n) or a table."""
    from .twolayer import _parse_law

    if not isinstance(value, str):
        return value
    text = value.strip()
    if text.startswith("power:"):
        try:
            n = float(text.split(":", 1)[1])
        except ValueError:
            raise InputError("pad.preload_law", value, "power:n with a number n >= 1") from None
        check_range("pad.preload_law", n, 1.0, 10.0)
        return ("power", n)
    return _parse_law(value, "pad.preload_law", ("none",))


def _check_load_table(table) -> np.ndarray:
    try:
        t = np.asarray(table, dtype=float)
    except (TypeError, ValueError):
        raise InputError("pad.preload_law", table, "deflection_m:load_N pairs") from None
    if t.ndim != 2 or t.shape[1] != 2 or t.shape[0] < 2:
        raise InputError("pad.preload_law", "table", "rows of (deflection m, load N), >= 2")
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise InputError("pad.preload_law", "table", "finite deflections and loads >= 0")
    if np.any(np.diff(t[:, 0]) <= 0) or np.any(np.diff(t[:, 1]) <= 0):
        raise InputError("pad.preload_law", "table", "strictly increasing deflections and "
                         "loads")
    if t[-1, 0] > 0.05:
        raise InputError("pad.preload_law", "table", "deflections in metres (< 0.05 m)")
    return t


def tangent_stiffness(law, preload: float, ky: float, preload_ref: float) -> float:
    """Vertical tangent stiffness (N/m per pad) of a preload law at ``preload`` (N)."""
    if isinstance(law, str):
        check_choice("pad.preload_law", law, ("none",))
        return ky
    check_positive("pad.preload", preload)
    if isinstance(law, tuple) and len(law) == 2 and law[0] == "power":
        check_positive("pad.preload_ref", preload_ref)
        return ky * (preload / preload_ref) ** (1.0 - 1.0 / law[1])
    from scipy.interpolate import PchipInterpolator
    from scipy.optimize import brentq

    t = _check_load_table(law)
    lo, hi = t[0, 1], t[-1, 1]
    if not lo <= preload <= hi:
        raise InputError("pad.preload", preload, f"a load within the table, [{lo:g}, {hi:g}] N")
    F = PchipInterpolator(t[:, 0], t[:, 1])
    d = t[np.searchsorted(t[:, 1], preload), 0] if preload in t[:, 1] else brentq(
        lambda x: float(F(x)) - preload, t[0, 0], t[-1, 0], xtol=1e-15, rtol=1e-14)
    return float(F.derivative()(d))


def law_from_config(get) -> PadLaw | None:
    """The configured PadLaw (validated), or None for a constant pad."""
    from .twolayer import _parse_law

    flaw = _parse_law(get("pad.frequency_law"), "pad.frequency_law", FREQUENCY_LAWS)
    law = PadLaw(frequency_law=flaw, zener_ratio=get("pad.zener_ratio"),
                 zener_alpha=get("pad.zener_alpha"), zener_frequency=get("pad.zener_frequency"),
                 temperature_law=get("pad.temperature_law"), temperature=get("pad.temperature"),
                 reference_temperature=get("pad.reference_temperature"),
                 wlf_c1=get("pad.wlf_c1"), wlf_c2=get("pad.wlf_c2"),
                 activation_energy=get("pad.activation_energy"))
    return None if law.constant else law


#: when the law keys matter (the dashboard shows their controls only then)
_ZENER = (("pad.frequency_law", ("zener",)),)
_SHIFTED = (("pad.frequency_law", ("!constant",)),)
_WLF = _SHIFTED + (("pad.temperature_law", ("wlf",)),)
_ARRH = _SHIFTED + (("pad.temperature_law", ("arrhenius",)),)
_POWER = (("pad.preload_law", ("power:*",)),)


def _register():
    from .config import Key, register_key, register_pad_hook

    pad = ("single", "bibloc", "monobloc")
    g = dict(group="pads", applies_to=pad)
    keys = [
        (Key("pad.frequency_law", "str", "-", "pad stiffness vs frequency (master curve): "
             "constant, zener or f:factor,...", choices=FREQUENCY_LAWS,
             source="fractional Zener: Bagley & Torvik 1983, Fenander 1997", **g), "constant"),
        (Key("pad.zener_ratio", "float", "-", "Zener high- to low-frequency stiffness ratio",
             low=1.0, high=10.0, source="illustrative default", relevant_when=_ZENER, **g), 3.0),
        (Key("pad.zener_alpha", "float", "-", "Zener fractional order", low=0.05, high=1.0,
             source="illustrative default", relevant_when=_ZENER, **g), 0.4),
        (Key("pad.zener_frequency", "float", "Hz", "Zener transition frequency 1/(2 pi tau)",
             low=10.0, high=1e6, log=True, source="illustrative default",
             relevant_when=_ZENER, **g), 2000.0),
        (Key("pad.temperature", "float", "degC", "pad temperature", low=-30.0, high=70.0,
             source="time-temperature superposition", **g), 20.0),
        (Key("pad.reference_temperature", "float", "degC", "temperature of the master curve",
             low=-30.0, high=70.0, source="master curve", relevant_when=_SHIFTED, **g), 20.0),
        (Key("pad.temperature_law", "str", "-", "shift factor: wlf or arrhenius",
             choices=TEMPERATURE_LAWS, source="Williams, Landel & Ferry 1955",
             relevant_when=_SHIFTED, **g), "wlf"),
        (Key("pad.wlf_c1", "float", "-", "WLF constant C1", low=1.0, high=40.0,
             source="universal 8.86 (WLF 1955, T_ref = T_g + 50 K)",
             relevant_when=_WLF, **g), 8.86),
        (Key("pad.wlf_c2", "float", "K", "WLF constant C2", low=51.0, high=300.0,
             source="universal 101.6 K (WLF 1955)", relevant_when=_WLF, **g), 101.6),
        (Key("pad.activation_energy", "float", "J/mol", "Arrhenius activation energy",
             low=1e4, high=1e6, log=True, source="illustrative default",
             relevant_when=_ARRH, **g), 150e3),
        (Key("pad.preload_law", "str", "-", "vertical tangent stiffness vs preload: none, "
             "power:n (F ~ d^n) or deflection_m:load_N,...", choices=("none",),
             source="load-deflection curve", **g), "none"),
        (Key("pad.preload", "float", "N per pad", "static load on the pad (clip and wheel)",
             low=1e3, high=2e5, log=True, display_unit="kN", display_scale=1e-3,
             source="two clips of about 10 kN", **g), 20e3),
        (Key("pad.preload_ref", "float", "N per pad", "preload at which pad.ky is the "
             "tangent stiffness (power law)", low=1e3, high=2e5, log=True, display_unit="kN",
             display_scale=1e-3, source="data-sheet load", relevant_when=_POWER, **g), 20e3),
    ]
    for key, default in keys:
        register_key(key, default=default)

    def hook(get, pad):
        law = law_from_config(get)
        ky = tangent_stiffness(parse_preload_law(get("pad.preload_law")), get("pad.preload"),
                               pad.ky, get("pad.preload_ref"))
        if law is None and ky == pad.ky:
            return pad
        return replace(pad, ky=ky, law=law)

    register_pad_hook(hook)


_register()
