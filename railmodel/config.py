"""Flat, serialisable track configuration: presets and ``KEY=VALUE`` settings.

A configuration is a mapping of dotted keys to plain values (SI units), e.g.
``{"rail.profile": "60E1", "pad.ky": 120e6, "curvature_radius": inf}``. It is
what the CLI's ``--preset``/``--set``, the app's controls, the URL and the
saved JSON files share; :func:`build_track` turns it into a validated
:class:`~railmodel.track.Track` (the dataclasses do the range checks, so
errors name the field, the value and the allowed range).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Mapping

from .beam import ModelOptions
from .errors import InputError, check_choice
from .sections import SECTIONS, get_section
from .support import FreeRail, Pad, SingleLayerSupport
from .track import Track

__all__ = ["Key", "KEYS", "PRESETS", "Preset", "preset_config", "build_track", "parse_value",
           "resolve_config", "analysis_settings", "track_config", "register_key",
           "register_preset", "register_section_resolver", "resolve_section",
           "register_support_builder", "register_pad_hook", "register_track_hook",
           "register_support_wrapper", "check_key_value", "parse_sets"]


def _bool(text: str) -> bool:
    t = text.strip().lower()
    if t in ("1", "true", "yes", "on"):
        return True
    if t in ("0", "false", "no", "off"):
        return False
    raise ValueError(text)


def _float(text: str) -> float:
    return float(text.strip())


@dataclass(frozen=True)
class Key:
    """One configuration key: type, SI unit, meaning and UI hints.

    ``low``/``high`` are the SI range offered by sliders (the dataclasses do
    the authoritative validation); ``log`` asks for a log slider;
    ``display_unit``/``display_scale`` convert SI to what the UI shows
    (shown = SI * display_scale); ``group`` is the sidebar section; ``choices``
    lists allowed strings; ``applies_to`` names the support types the key
    matters for (empty: all); ``relevant_when`` names the other keys' values the key
    matters for, ``((other_key, (value, ...)), ...)``, all of them required: a value
    ``x`` matches equal, ``x*`` a prefix, ``!x`` anything else (the dashboard shows the
    control only then; the solver reads the key regardless).
    """

    name: str
    kind: str  # "float", "bool", "str"; "float?" and "str?" also allow None
    unit: str
    doc: str
    group: str = "track"
    low: float | None = None
    high: float | None = None
    log: bool = False
    display_unit: str = ""
    display_scale: float = 1.0
    choices: tuple = ()
    applies_to: tuple = ()
    source: str = ""
    #: authoritative SI range (low, high) of a float key, finite, checked by
    #: check_key_value; ``also`` lists values accepted besides it (inf: straight track);
    #: ``constraint`` states a cross-field limit (checked by the dataclasses)
    limits: tuple = ()
    also: tuple = ()
    constraint: str = ""
    relevant_when: tuple = ()

    def relevant(self, get) -> bool:
        """Whether the key matters under the values ``get(name)`` gives (``relevant_when``)."""
        return all(any(_matches(get(other), want) for want in values)
                   for other, values in self.relevant_when)

    def allowed(self) -> str:
        """The allowed values in words (``railmodel keys``, error messages)."""
        if self.kind == "bool":
            text = "true or false"
        elif self.choices:
            text = "one of " + ", ".join(self.choices)
        elif self.limits:
            unit = "" if self.unit in ("-", "") else f" {self.unit}"
            text = f"a number in [{self.limits[0]:g}, {self.limits[1]:g}]{unit}"
            text += "".join(f" or {v:g}" for v in self.also)
            if self.kind == "float?":
                text += " or none"
        else:
            text = "a name" if self.kind.startswith("str") else f"a number ({self.unit})"
        return text + (f"; {self.constraint}" if self.constraint else "")

    def parse(self, text: str):
        try:
            if self.kind == "bool":
                return _bool(text)
            if self.kind.endswith("?") and text.strip().lower() in ("", "none", "default"):
                return None
            if self.kind in ("str", "str?"):
                return text.strip()
            return _float(text)
        except ValueError:
            raise InputError(self.name, text, {"bool": "true or false", "str": "a name",
                                                "str?": "a name or none",
                                                "float": f"a number ({self.unit})",
                                                "float?": f"a number ({self.unit}) or none"
                                                }[self.kind]) from None


def _matches(value, want: str) -> bool:
    text = "" if value is None else str(value)
    if want.startswith("!"):
        return text != want[1:]
    if want.endswith("*"):
        return text.startswith(want[:-1])
    return text == want


_PAD = ("single", "bibloc", "monobloc")
_K = [
    Key("rail.profile", "str", "-", "rail section", group="rail", choices=tuple(SECTIONS),
        source="Tables 2.1, 5.3"),
    Key("rail.loss_factor", "float", "-", "rail loss factor on E and G", group="rail",
        low=0.001, high=0.1, log=True, source="Section 5.1, Table 5.1 (0.02)"),
    Key("support.type", "str", "-", "track type: single, free",
        group="support", choices=("single", "free"), source="Chapters 3-4"),
    Key("pad.kx", "float", "N/m per pad", "pad axial stiffness", group="pads", low=1e6,
        high=2e9, log=True, display_unit="MN/m", display_scale=1e-6, applies_to=_PAD,
        source="Table 3.2 (40 MN/m)"),
    Key("pad.ky", "float", "N/m per pad", "pad vertical stiffness", group="pads", low=1e6,
        high=5e9, log=True, display_unit="MN/m", display_scale=1e-6, applies_to=_PAD,
        source="Table 3.2 (120 MN/m)"),
    Key("pad.kz", "float", "N/m per pad", "pad lateral stiffness", group="pads", low=1e6,
        high=2e9, log=True, display_unit="MN/m", display_scale=1e-6, applies_to=_PAD,
        source="Table 3.2 (40 MN/m)"),
    Key("pad.eta_x", "float", "-", "pad axial loss factor", group="pads", low=0.0, high=1.0,
        applies_to=_PAD, source="Table 5.1 (0.2)"),
    Key("pad.eta_y", "float", "-", "pad vertical loss factor", group="pads", low=0.0,
        high=1.0, applies_to=_PAD, source="Table 5.1 (0.25)"),
    Key("pad.eta_z", "float", "-", "pad lateral loss factor", group="pads", low=0.0, high=1.0,
        applies_to=_PAD, source="Table 5.1 (0.2)"),
    Key("pad.width", "float?", "m", "pad width l_p for the rotational pad stiffness "
        "(none: rail foot width)", group="pads", low=0.05, high=0.3, display_unit="mm",
        display_scale=1e3, applies_to=_PAD, source="eqs 3.19-3.21"),
    Key("sleeper_spacing", "float", "m", "sleeper spacing", group="support", low=0.3,
        high=1.0, display_unit="m", source="Table 3.2 (0.6 m)"),
    Key("support.location", "str", "-", "where the pads act on the rail", group="model",
        choices=("foot", "centroid"), source="Sections 3.5-3.6"),
    Key("support.y_f", "float?", "m", "support height below the centroid "
        "(none: the rail foot)", group="model", low=0.0, high=0.15, display_unit="mm",
        display_scale=1e3, source="Fig. 3.13"),
    Key("support.z_f", "float", "m", "lateral offset of the support centre", group="model",
        low=-0.05, high=0.05, display_unit="mm", display_scale=1e3, source="eq. 3.28"),
    Key("curvature_radius", "float", "m", "horizontal curvature radius (inf: straight)",
        group="rail", low=4.0, high=10000.0, log=True, display_unit="m",
        source="Sections 2.8, 5.4"),
    Key("model.torsion", "bool", "-", "include torsion (theta_x)", group="model",
        source="Section 5.5"),
    Key("model.warping", "bool", "-", "restrained warping (off: Saint-Venant, 6 DOFs)",
        group="model", source="Sections 2.5, 5.5"),
    Key("model.eccentricity", "bool", "-", "shear-centre eccentricity", group="model",
        source="Sections 2.7, 5.5"),
    Key("classical.xdb", "float", "dB", "XdB of the classical cross receptance",
        group="classical", low=-40.0, high=0.0, source="eq. 5.6, Table 5.6"),
]
#: authoritative limits of the track keys (SI): wide enough for limiting cases (a
#: rigid 1e12 N/m pad), finite so that the operators stay finite (pad.ky = 1e308 overflows)
_LIMITS = {
    "rail.loss_factor": (0.0, 1.0), "pad.kx": (1e3, 1e12), "pad.ky": (1e3, 1e12),
    "pad.kz": (1e3, 1e12), "pad.eta_x": (0.0, 10.0), "pad.eta_y": (0.0, 10.0),
    "pad.eta_z": (0.0, 10.0), "pad.width": (0.01, 1.0), "sleeper_spacing": (0.01, 5.0),
    "support.y_f": (-0.5, 0.5), "support.z_f": (-0.2, 0.2), "curvature_radius": (0.5, 1e9),
    "classical.xdb": (-60.0, 0.0),
}
_K = [Key(**{**k.__dict__, "limits": _LIMITS[k.name],
             "also": (math.inf,) if k.name == "curvature_radius" else (),
             "constraint": "> the rail height" if k.name == "curvature_radius" else ""})
      if k.name in _LIMITS else k for k in _K]
_KEYS: dict[str, Key] = {k.name: k for k in _K}
#: all configuration keys (read-only view; modules add theirs with register_key)
KEYS: Mapping[str, Key] = MappingProxyType(_KEYS)

SUPPORT_TYPES = ["single", "free"]
_SUPPORT_BUILDERS: dict = {}


def register_support_builder(kind: str, fn) -> None:
    """Add a support type: ``fn(get, pad, single) -> support`` where ``get(key)``
    reads the configuration, ``pad`` is the configured Pad and ``single`` the
    single-layer support built from the pad keys (its geometry fields reused)."""
    if kind not in SUPPORT_TYPES:
        SUPPORT_TYPES.append(kind)
    _SUPPORT_BUILDERS[kind] = fn
    key = _KEYS["support.type"]
    _KEYS["support.type"] = Key(**{**key.__dict__, "choices": tuple(SUPPORT_TYPES),
                                   "doc": "track type: " + ", ".join(SUPPORT_TYPES)})

_SUPPORT_WRAPPERS: list = []


def register_support_wrapper(fn) -> None:
    """Add ``fn(get, support) -> support``, applied to every built support (e.g. its layout)."""
    _SUPPORT_WRAPPERS.append(fn)

#: keys that configure an analysis rather than the track
ANALYSIS_KEYS: list[str] = ["classical.xdb"]


@dataclass(frozen=True)
class Preset:
    name: str
    description: str
    values: Mapping[str, Any]


_BASE = {
    "rail.profile": "60E1", "support.type": "single", "rail.loss_factor": 0.02,
    "pad.kx": 40e6, "pad.ky": 120e6, "pad.kz": 40e6,
    "pad.eta_x": 0.2, "pad.eta_y": 0.25, "pad.eta_z": 0.2, "pad.width": None,
    "sleeper_spacing": 0.6, "support.location": "foot", "support.y_f": None, "support.z_f": 0.0,
    "curvature_radius": math.inf,
    "model.torsion": True, "model.warping": True, "model.eccentricity": True,
    "classical.xdb": -10.0,
}

_PRESET_LIST = [
    Preset("thesis-soft",
           "60E1 (Table 2.1) on soft pads (Table 3.2: 40/120/40 MN/m per pad, 0.6 m spacing), "
           "loss factors of Table 5.1 (rail 0.02, pads 0.2/0.25/0.2), support at the rail foot "
           "(thesis Sections 3.6 and 5.2)", _BASE),
    Preset("free-60E1", "free 60E1 rail (no support; thesis Sections 2.4 and 3.4)",
           {**_BASE, "support.type": "free"}),
    Preset("thesis-centroid",
           "as thesis-soft with the pads acting at the centroid (thesis Section 3.5)",
           {**_BASE, "support.location": "centroid"}),
]
_PRESETS: dict[str, Preset] = {p.name: p for p in _PRESET_LIST}
#: named tracks (read-only view; modules add theirs with register_preset)
PRESETS: Mapping[str, Preset] = MappingProxyType(_PRESETS)


def register_key(key: Key, *, default, analysis: bool = False) -> None:
    """Add a configuration key (modules that extend the model call this at import).

    ``default`` is its value in every preset that does not set it;
    ``analysis=True`` marks a setting of an analysis (noise, classical model)
    rather than of the track, which :func:`build_track` does not receive.
    """
    _KEYS[key.name] = key
    _BASE.setdefault(key.name, default)
    for p in _PRESETS.values():
        if key.name not in p.values:
            object.__setattr__(p, "values", MappingProxyType({**p.values, key.name: default}))
    if analysis and key.name not in ANALYSIS_KEYS:
        ANALYSIS_KEYS.append(key.name)


def register_preset(preset: Preset) -> None:
    """Add a named track (values missing from it take the thesis-soft ones)."""
    _PRESETS[preset.name] = Preset(preset.name, preset.description,
                                   MappingProxyType({**_BASE, **preset.values}))


def preset_config(name: str) -> dict[str, Any]:
    if name not in PRESETS:
        raise InputError("preset", name, "one of " + ", ".join(PRESETS))
    return dict(PRESETS[name].values)


def parse_sets(items, field: str = "--set") -> dict[str, str]:
    """``KEY=VALUE`` items (the CLIs' repeatable ``--set``) as {key: value text}.

    Keys are stripped, values kept as given (parsed later by :func:`resolve_config`);
    a later item overrides an earlier one; an item without ``=`` raises one
    InputError naming ``field``.
    """
    out = {}
    for item in items:
        if "=" not in item:
            raise InputError(field, item, "KEY=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = v
    return out


def parse_value(key: str, text: str):
    if key not in KEYS:
        raise InputError("--set", key, "a key among " + ", ".join(KEYS))
    return KEYS[key].parse(text)


def check_key_value(name: str, value):
    """InputError unless ``value`` lies in the key's limits (float keys with limits)."""
    key = KEYS[name]
    if not key.kind.startswith("float"):
        return value
    if not key.limits:  # a key registered without limits: its documented range
        if key.low is None or key.high is None:
            return value
        key = Key(**{**key.__dict__, "limits": (key.low, key.high)})
    if value is None and key.kind == "float?":
        return value
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if ok and value not in key.also:
        ok = math.isfinite(value) and key.limits[0] <= value <= key.limits[1]
    if not ok:
        raise InputError(name, value, key.allowed())
    return value


def resolve_config(preset: str = "thesis-soft", sets: Mapping[str, Any] | None = None,
                   ) -> dict[str, Any]:
    """Preset values updated with ``sets`` (strings are parsed; the limits are checked
    by :func:`build_track`)."""
    cfg = preset_config(preset)
    for key, value in (sets or {}).items():
        if key not in KEYS:
            raise InputError("--set", key, "a key among " + ", ".join(KEYS))
        cfg[key] = KEYS[key].parse(value) if isinstance(value, str) else value
    return cfg


def analysis_settings(cfg: Mapping[str, Any]) -> dict[str, Any]:
    return {k: cfg[k] for k in ANALYSIS_KEYS if k in cfg}


_SECTION_RESOLVERS: list = []


def register_section_resolver(fn) -> None:
    """Add a resolver ``fn(cfg) -> RailSection | None`` (tried before the tables).

    Used by modules that derive sections from geometry or custom outlines; a
    resolver returns None when the configuration is not its business.
    """
    _SECTION_RESOLVERS.insert(0, fn)


def resolve_section(cfg: Mapping[str, Any]):
    """The RailSection a configuration asks for (registered resolvers first)."""
    for fn in _SECTION_RESOLVERS:
        section = fn(cfg)
        if section is not None:
            return section
    return get_section(cfg.get("rail.profile", _BASE["rail.profile"]))


def track_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """The track part of a configuration (analysis settings removed)."""
    return {k: v for k, v in cfg.items() if k not in ANALYSIS_KEYS}


def build_track(cfg: Mapping[str, Any]) -> Track:
    """A validated Track from a flat configuration (every key's limits checked, analysis
    settings included; the track ignores the analysis settings)."""
    unknown = [k for k in cfg if k not in KEYS]
    if unknown:
        raise InputError("config", unknown[0], "a key among " + ", ".join(KEYS))
    for name, value in cfg.items():
        check_key_value(name, value)
    cfg = track_config(cfg)
    get = lambda k: cfg.get(k, _BASE.get(k))  # noqa: E731
    section = resolve_section(cfg)
    pad = Pad(kx=get("pad.kx"), ky=get("pad.ky"), kz=get("pad.kz"), eta_x=get("pad.eta_x"),
              eta_y=get("pad.eta_y"), eta_z=get("pad.eta_z"), width=get("pad.width"))
    for hook in _PAD_HOOKS:
        pad = hook(get, pad)
    kind = check_choice("support.type", get("support.type"), SUPPORT_TYPES)
    single = SingleLayerSupport(pad=pad, sleeper_spacing=get("sleeper_spacing"),
                                location=get("support.location"), y_f=get("support.y_f"),
                                z_f=get("support.z_f"))
    if kind == "free":
        support = FreeRail(sleeper_spacing=get("sleeper_spacing"))
    elif kind == "single":
        support = single
    else:
        support = _SUPPORT_BUILDERS[kind](get, pad, single)
    for wrap in _SUPPORT_WRAPPERS:
        support = wrap(get, support)
    options = ModelOptions(torsion=get("model.torsion"), warping=get("model.warping"),
                           eccentricity=get("model.eccentricity"))
    track = Track(section=section, support=support, rail_loss_factor=get("rail.loss_factor"),
                  curvature_radius=get("curvature_radius"), options=options)
    for hook in _TRACK_HOOKS:
        track = hook(get, track)
    return track


_PAD_HOOKS: list = []
_TRACK_HOOKS: list = []


def register_pad_hook(fn) -> None:
    """Add ``fn(get, pad) -> Pad``, applied to the configured pad before the support is
    built (pad laws: railmodel.pads)."""
    _PAD_HOOKS.append(fn)


def register_track_hook(fn) -> None:
    """Add ``fn(get, track) -> Track``, applied to the built track (rail dampers:
    railmodel.dampers)."""
    _TRACK_HOOKS.append(fn)
