"""Dashboard state: a railmodel configuration plus view settings (no panel import).

:class:`AppState` is a ``param.Parameterized`` that runs headless (tests,
scripts): it holds one flat railmodel configuration dict (dotted keys, SI
values, see :mod:`railmodel.config`), the frequency grid, the view settings
and an optional pinned reference. Every change goes through railmodel's own
parsing and validation (``Key.parse``, ``build_track``,
``analysis.frequency_grid``); a rejected change leaves the last good state in
place and records the :class:`~railmodel.errors.InputError` text under the
field name in ``errors``, so the view can show it next to the control.

Saved configurations and URLs use the same flat keys as the CLI's ``--set``.
Non-finite numbers (a straight track's ``curvature_radius``) are written as
the strings ``"inf"``/``"-inf"`` so the JSON is standard.
"""

from __future__ import annotations

import json
import math
import re
from typing import Any, Mapping

import param

from railmodel import analysis
from railmodel.config import KEYS, PRESETS, build_track, preset_config
from railmodel.configfile import config_to_jsonable, decode_value, encode_value
from railmodel.errors import InputError

from . import inputs
from . import points as pts

__all__ = ["AppState", "VIEW_SETTINGS", "config_to_jsonable", "config_from_jsonable",
           "freeze", "check_frequencies", "N_MAX", "F_LOW", "F_HIGH", "MAX_OVERLAYS",
           "MAX_OVERLAY_NAME", "check_overlay_name", "overlay_query", "parse_overlay_query"]

#: the app's frequency grid: at most N_MAX points (the CLI allows 100000: one session
#: must not block a shared server), frequencies in [F_LOW, F_HIGH] Hz
N_MAX = 2000
F_LOW, F_HIGH = 0.1, 50000.0

#: view settings saved with a configuration and carried in the URL: name -> type
VIEW_SETTINGS = {"fmin": float, "fmax": float, "n": int, "shape_frequency": float,
                 "shape_scale": float, "classical": bool, "per_wave": bool,
                 "quantity": str, "points": str}


#: named overlays (app.overlays) a session keeps and a link carries, and their names' length
MAX_OVERLAYS = 5
MAX_OVERLAY_NAME = 40
#: a link's overlays: ``overlay1=NAME;KEY=VALUE;...`` (the keys where the overlay differs
#: from the link's own configuration, values as the link's; ``;`` and ``\\`` in a name or
#: value escaped with a backslash)
_OVERLAY_PARAM = re.compile(r"overlay(\d{1,3})$")


def check_overlay_name(name, taken=()) -> str:
    """An overlay name: 1 to MAX_OVERLAY_NAME printable characters, not used yet."""
    text = re.sub(r"\s+", " ", str(name if name is not None else "")).strip()
    if not text or len(text) > MAX_OVERLAY_NAME or re.search(r"[\x00-\x1f\x7f]", text):
        raise InputError("overlay name", text[:MAX_OVERLAY_NAME + 3],
                         f"1 to {MAX_OVERLAY_NAME} printable characters")
    if text in taken:
        raise InputError("overlay name", text, "a name not used by another overlay")
    return text


def _query_value(v) -> str:
    """A configuration value as a link writes it (exact floats, "none", "inf")."""
    if v is None:
        return "none"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(_encode(v))
    return str(_encode(v))


def _esc(text: str) -> str:
    return str(text).replace("\\", "\\\\").replace(";", "\\;")


def _fields(text: str) -> list[str]:
    """``a;b\\;c`` -> ["a", "b;c"] (the escapes of :func:`_esc` undone)."""
    out, cur, it = [], [], iter(str(text))
    for ch in it:
        if ch == "\\":
            cur.append(next(it, ""))
        elif ch == ";":
            out.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    out.append("".join(cur))
    return out


def overlay_query(overlays, config: Mapping[str, Any]) -> dict[str, str]:
    """``{"overlay1": "NAME;KEY=VALUE;..."}`` of named overlays [(name, configuration)]:
    each with the keys where it differs from ``config`` (the link's configuration)."""
    q = {}
    for i, (name, cfg) in enumerate(overlays, start=1):
        keys = [k for k in dict.fromkeys([*cfg, *config]) if k in cfg and
                cfg.get(k) != config.get(k)]
        q[f"overlay{i}"] = ";".join([_esc(name)] + [f"{k}={_esc(_query_value(cfg[k]))}"
                                                    for k in keys])
    return q


def parse_overlay_query(query: Mapping[str, str], config: Mapping[str, Any]
                        ) -> tuple[list, list[str]]:
    """(overlays [(name, configuration)], messages) of a link's ``overlayN`` entries over
    the link's configuration: each checked (name, keys, values, the track railmodel
    builds); a wrong entry is left out and named in the messages, never applied."""
    items, msgs = [], []
    entries = sorted(((int(m.group(1)), k) for k in query
                      if (m := _OVERLAY_PARAM.match(k))))
    for _, k in entries:
        what = k
        try:
            if len(items) >= MAX_OVERLAYS:
                raise InputError("overlays", len(items) + 1, f"at most {MAX_OVERLAYS}")
            name, *pairs = _fields(query[k])
            name = check_overlay_name(name, [n for n, _ in items])
            what = f"{k} ({name})"
            cfg = dict(config)
            for pair in pairs:
                key, eq, value = pair.partition("=")
                if not eq:
                    raise InputError("overlay setting", pair, "KEY=VALUE")
                cfg[key.strip()] = _decode(key.strip(), value)
            build_track(inputs.solver_config(cfg))
        except InputError as exc:
            msgs.append(f"{what} left out: {exc}")
            continue
        items.append((name, cfg))
    return items, msgs


def freeze(cfg: Mapping[str, Any]) -> tuple:
    """Hashable form of a configuration (the cache key of every compute stage)."""
    return tuple(sorted(cfg.items()))


_encode = encode_value  # railmodel.configfile's: one encoding of saved configurations


def _decode(key: str, value):
    """A JSON/URL value of ``key`` as the configuration value (railmodel.configfile's
    decoding; a file named by a string value is checked as the app allows it)."""
    if key not in KEYS:
        raise InputError("config", key, "a configuration key (railmodel keys lists them)")
    v = decode_value(key, value)  # None: "none"/default; build_track decides
    return inputs.check_file_value(key, v) if isinstance(value, str) else v


def check_frequencies(fmin, fmax, n) -> None:
    """The app's limits on the frequency grid, named as the controls are (f min, f max,
    points); InputError otherwise."""
    for name, v in (("f min", fmin), ("f max", fmax)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not \
                math.isfinite(v) or not F_LOW <= v <= F_HIGH:
            raise InputError(name, v, f"a frequency in [{F_LOW:g}, {F_HIGH:g}] Hz")
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= N_MAX:
        raise InputError("points", n, f"an integer in [2, {N_MAX}]")
    if not fmax > fmin:
        raise InputError("f max", fmax, f"a frequency above f min = {fmin:g} Hz")


def config_from_jsonable(values: Mapping[str, Any]) -> dict:
    return {k: _decode(k, v) for k, v in values.items()}


class AppState(param.Parameterized):
    """One dashboard session's inputs (railmodel configuration + view settings)."""

    preset = param.String(default="thesis-soft", doc="preset the configuration started from")
    config = param.Dict(default={}, doc="flat railmodel configuration (SI)")
    fmin = param.Number(default=10.0, doc="lowest frequency, Hz")
    fmax = param.Number(default=5000.0, doc="highest frequency, Hz")
    n = param.Integer(default=400, doc="number of log-spaced frequencies")
    shape_frequency = param.Number(default=500.0, bounds=(1.0, 20000.0),
                                   doc="frequency of the wave-shape view, Hz")
    shape_scale = param.Number(default=1.0, bounds=(0.0, 10.0),
                               doc="displacement scale of the wave-shape view")
    classical = param.Boolean(default=False, doc="overlay the classical Timoshenko model")
    per_wave = param.Boolean(default=False, doc="show per-wave mobility contributions")
    quantity = param.String(default="mobility",
                            doc="mobility view: receptance, mobility or accelerance")
    points = param.String(default=pts.join(pts.DEFAULT),
                          doc="mobility view: app.points specs joined by ';'")
    overlays = param.List(default=[], doc="named overlays [(name, configuration)] "
                          "(app.overlays.Overlays follows them); carried in the URL")
    reference = param.Dict(default=None, allow_None=True,
                           doc="pinned reference: {'config': ..., 'settings': ...}")
    errors = param.Dict(default={}, doc="field -> InputError message of the last rejection")

    def __init__(self, **params):
        super().__init__(**params)
        if not self.config:
            self.config = preset_config(self.preset)

    # --- validated changes ---------------------------------------------------------
    def _error(self, field: str, exc: Exception | None) -> None:
        errs = dict(self.errors)
        if exc is None:
            errs.pop(field, None)
        else:
            errs[field] = str(exc)
        if errs != self.errors:
            self.errors = errs

    def try_update(self, changes: Mapping[str, Any], field: str = "config") -> str | None:
        """Apply configuration changes if railmodel accepts them; the error text or None."""
        try:
            new = dict(self.config)
            for key, value in changes.items():
                new[key] = _decode(key, value)
            build_track(inputs.solver_config(new))
        except InputError as exc:
            self._error(field, exc)
            return str(exc)
        self._error(field, None)
        if new != self.config:
            self.config = new
        return None

    def set_key(self, key: str, value) -> str | None:
        return self.try_update({key: value}, field=key)

    def set_typed(self, text: str) -> str | None:
        """A typed ``KEY=VALUE`` (as the CLI's ``--set``, SI units)."""
        if "=" not in text:
            exc = InputError("setting", text, "KEY=VALUE, e.g. pad.ky=200e6")
            self._error("typed", exc)
            return str(exc)
        k, v = (s.strip() for s in text.split("=", 1))
        return self.try_update({k: v}, field="typed")

    def load_preset(self, name: str) -> str | None:
        try:
            cfg = preset_config(name)
        except InputError as exc:
            self._error("preset", exc)
            return str(exc)
        self._error("preset", None)
        self.param.update(preset=name, config=cfg)
        return None

    def set_mobility(self, quantity: str | None = None, specs=None) -> str | None:
        """Quantity and points of the mobility view (:mod:`app.points`); error or None."""
        try:
            q = pts.check_quantity(self.quantity if quantity is None else quantity)
            p = pts.check_points(self.points if specs is None else
                                    specs if isinstance(specs, str) else pts.join(specs))
        except InputError as exc:
            self._error("mobility", exc)
            return str(exc)
        self._error("mobility", None)
        self.param.update(quantity=q, points=p)
        return None

    def set_frequencies(self, fmin: float, fmax: float, n: int) -> str | None:
        try:
            check_frequencies(fmin, fmax, n)
        except InputError as exc:
            self._error("frequency", exc)
            return str(exc)
        self._error("frequency", None)
        self.param.update(fmin=float(fmin), fmax=float(fmax), n=int(n))
        return None

    @property
    def frequency(self):
        return analysis.frequency_grid(self.fmin, self.fmax, self.n)

    @property
    def key(self) -> tuple:
        return freeze(self.config)

    @property
    def support_type(self) -> str:
        return self.config.get("support.type", "single")

    def visible_keys(self) -> list[str]:
        """Keys whose ``applies_to`` includes the current support type (or is empty) and
        that matter under the other keys' values (``Key.relevant_when``: the Zener
        constants only for a Zener pad, for instance)."""
        st = self.support_type
        get = self.config.get
        return [k for k, meta in KEYS.items()
                if (not meta.applies_to or st in meta.applies_to) and meta.relevant(get)]

    # --- settings, reference -------------------------------------------------------
    def settings(self) -> dict:
        return {name: getattr(self, name) for name in VIEW_SETTINGS}

    def pin(self) -> None:
        self.reference = {"config": dict(self.config), "settings": self.settings()}

    def unpin(self) -> None:
        self.reference = None

    def differences(self) -> list[tuple[str, Any, Any]]:
        """(key, reference value, current value) for every key that differs from the pin."""
        if not self.reference:
            return []
        ref = self.reference["config"]
        keys = list(dict.fromkeys([*ref, *self.config]))
        return [(k, ref.get(k), self.config.get(k)) for k in keys
                if ref.get(k) != self.config.get(k)]

    # --- JSON and URL --------------------------------------------------------------
    def to_json(self) -> str:
        """The saved configuration; with named overlays, ``"overlays"``: [{"name",
        "config": the keys where the overlay differs from this configuration}]."""
        doc = {"railmodel_config": 1, "preset": self.preset,
               "config": config_to_jsonable(self.config), "settings": self.settings()}
        if self.overlays:
            doc["overlays"] = [{"name": name, "config": config_to_jsonable(
                {k: v for k, v in cfg.items() if self.config.get(k) != v})}
                for name, cfg in self.overlays]
        return json.dumps(doc, indent=1)

    @staticmethod
    def _check_saved_overlays(entries, config: Mapping[str, Any]) -> list:
        """The ``"overlays"`` of a saved configuration over its ``config``; InputError
        naming the first wrong entry."""
        if not isinstance(entries, list) or len(entries) > MAX_OVERLAYS:
            raise InputError("overlays", type(entries).__name__ if not isinstance(
                entries, list) else f"{len(entries)} entries",
                f"a list of at most {MAX_OVERLAYS} {{name, config}} objects")
        items: list = []
        for i, e in enumerate(entries):
            if not isinstance(e, dict) or not isinstance(e.get("config", {}), dict):
                raise InputError(f"overlays[{i}]", type(e).__name__,
                                 "an object with a name and a 'config' object")
            name = check_overlay_name(e.get("name"), [n for n, _ in items])
            cfg = {**config, **config_from_jsonable(e.get("config", {}))}
            try:
                build_track(inputs.solver_config(cfg))
            except InputError as exc:
                raise InputError(f"overlays[{i}] ({name})", "configuration",
                                 str(exc)) from None
            items.append((name, cfg))
        return items

    def load_json(self, text: str | bytes) -> str | None:
        """Replace the state by a saved configuration; the error text or None."""
        try:
            try:
                doc = json.loads(text)
            except (ValueError, UnicodeDecodeError) as exc:
                raise InputError("config file", "not JSON", "a railmodel configuration "
                                 f"JSON file ({exc.__class__.__name__})") from None
            if not isinstance(doc, dict) or not isinstance(doc.get("config"), dict):
                raise InputError("config file", type(doc).__name__,
                                 "an object with a 'config' object")
            preset = doc.get("preset", "thesis-soft")
            if preset not in PRESETS:
                raise InputError("preset", preset, "one of " + ", ".join(PRESETS))
            cfg = {**preset_config(preset), **config_from_jsonable(doc["config"])}
            build_track(inputs.solver_config(cfg))
            settings = self._check_settings(doc.get("settings", {}))
            named = {} if "overlays" not in doc else {
                "overlays": self._check_saved_overlays(doc["overlays"], cfg)}
        except InputError as exc:
            self._error("load", exc)
            return str(exc)
        self._error("load", None)
        self.param.update(preset=preset, config=cfg, **settings, **named)
        return None

    def _check_settings(self, values: Mapping[str, Any]) -> dict:
        out = {}
        for name, value in values.items():
            if name not in VIEW_SETTINGS:
                raise InputError("settings", name, "one of " + ", ".join(VIEW_SETTINGS))
            typ = VIEW_SETTINGS[name]
            try:
                if typ is bool:
                    v = value if isinstance(value, bool) else KEYS["model.torsion"].parse(
                        str(value))
                else:
                    v = typ(value)
            except (TypeError, ValueError, InputError):
                raise InputError(name, value, typ.__name__) from None
            out[name] = v
        merged = {**self.settings(), **out}
        check_frequencies(merged["fmin"], merged["fmax"], merged["n"])
        merged["quantity"] = pts.check_quantity(merged["quantity"])
        merged["points"] = pts.check_points(merged["points"])
        for name in ("quantity", "points"):
            if name in out:
                out[name] = merged[name]
        for name in ("shape_frequency", "shape_scale"):
            lo, hi = self.param[name].bounds
            if not lo <= merged[name] <= hi:
                raise InputError(name, merged[name], f"a number in [{lo:g}, {hi:g}]")
        return out

    def query(self) -> dict[str, str]:
        """URL query: the preset, the keys that differ from it and the view settings."""
        base = preset_config(self.preset)
        q = {"preset": self.preset}
        for k, v in self.config.items():
            if base.get(k) != v:
                q[k] = _query_value(v)
        for name in VIEW_SETTINGS:
            if getattr(self, name) != self.param[name].default:
                q[name] = str(getattr(self, name))
        q.update(overlay_query(self.overlays, self.config))  # named overlays, as diffs
        return q

    def load_query(self, query: Mapping[str, str]) -> str | None:
        """Apply a URL query written by :meth:`query`; the error text or None.

        A link with a wrong entry (an unknown name, a value out of range, a server
        path) still applies its valid entries; each wrong one is reported under
        ``errors["url"]``."""
        q = dict(query)
        preset = q.pop("preset", self.preset)
        settings = {k: q.pop(k) for k in list(q) if k in VIEW_SETTINGS}
        links = {k: q.pop(k) for k in list(q) if _OVERLAY_PARAM.match(k)}
        err = self.load_json(json.dumps({"preset": preset, "config": q,
                                         "settings": settings}))
        if err is None:
            msgs = self._load_overlays(links)
            text = "link: " + "; ".join(msgs) if msgs else None
            self._set_error_text("url", text)
            return text
        self._error("load", None)
        msgs = []
        if preset not in PRESETS:
            msgs.append(str(InputError("preset", preset, "one of " + ", ".join(PRESETS))))
            preset = self.preset
        cfg = preset_config(preset)
        for key, value in q.items():
            try:
                trial = {**cfg, key: _decode(key, value)}
                build_track(inputs.solver_config(trial))
                cfg = trial
            except InputError as exc:
                msgs.append(str(exc))
        good: dict = {}
        for name, value in settings.items():
            try:
                good.update(self._check_settings({**good, name: value}))
            except InputError as exc:
                msgs.append(str(exc))
        self.param.update(preset=preset, config=cfg, **good)
        msgs += self._load_overlays(links)
        text = "link: " + "; ".join(msgs)
        self._set_error_text("url", text)
        return text

    def _load_overlays(self, links: Mapping[str, str]) -> list[str]:
        """The link's named overlays over the configuration now applied (the link's);
        the messages of the entries left out."""
        items, msgs = parse_overlay_query(links, self.config)
        if items != self.overlays:
            self.overlays = items
        return msgs

    def _set_error_text(self, field: str, text: str | None) -> None:
        errs = dict(self.errors)
        if text:
            errs[field] = text
        else:
            errs.pop(field, None)
        if errs != self.errors:
            self.errors = errs
