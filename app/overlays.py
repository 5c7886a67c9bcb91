"""Named overlays: configurations kept by name, drawn over the views and compared in a table.

An engineer keeps several variants ("soft pad", "USP"...) by name (at most
:data:`MAX_OVERLAYS`); each is drawn dash-dotted in its own colour over the
Dispersion (wavenumbers), Mobility, Decay (EN 15461 rates), Wave shapes (the
overlay's displaced outline) and Noise (total SPL) views, and the
difference table lists, for the current configuration and each overlay, the
keys that differ (display units), the overall A-weighted levels and the
cut-on frequencies, with each overlay's difference from the current one.
Overlay names are user input: shown only through :mod:`app.safe` (the table)
and as plot legend text (Bokeh draws it as canvas text, not markup).

:class:`Overlays` holds the list (no panel import); the compute-side functions
take the hashable snapshot :func:`snapshot` gives.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
import param

from railmodel.bands import a_weighting_db
from railmodel.config import KEYS
from railmodel.errors import InputError

from . import safe
from .state import MAX_OVERLAY_NAME, MAX_OVERLAYS, check_overlay_name, freeze

__all__ = ["MAX_OVERLAYS", "MAX_NAME", "COLORS", "Overlays", "display", "check_name",
           "shape_sets", "extend", "table_rows", "table_html"]

MAX_NAME = MAX_OVERLAY_NAME
#: one colour per overlay slot (none of the wave colours of app.views)
COLORS = ("#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4")
_DASH = "dashdot"
_COLOR_NAMES = dict(zip(COLORS, ("red", "green", "blue", "orange", "purple")))


def display(key: str, value) -> str:
    """A configuration value in the unit its control shows (MN/m, mm, km/h...)."""
    meta = KEYS.get(key)
    if value is None:
        return "none (default)"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or meta is None:
        return str(value)
    if math.isinf(value):
        return "straight" if key == "curvature_radius" else str(value)
    unit = meta.display_unit or ("" if meta.unit == "-" else meta.unit)
    return f"{value * meta.display_scale:.4g}" + (f" {unit}" if unit else "")


def check_name(name, taken=()) -> str:
    """An overlay name: 1 to MAX_NAME printable characters, not used yet
    (:func:`app.state.check_overlay_name`: a link's overlays are checked the same way)."""
    return check_overlay_name(name, taken)


class Overlays(param.Parameterized):
    """The session's named overlays: [{"name", "color", "config", "settings"}]."""

    items = param.List(default=[], doc="named overlays, oldest first")
    error = param.String(default="", doc="message of the last rejected change")

    def names(self) -> list[str]:
        return [o["name"] for o in self.items]

    def add(self, name, state) -> str | None:
        """Keep the state's configuration under ``name``; the error text or None."""
        try:
            if len(self.items) >= MAX_OVERLAYS:
                raise InputError("overlays", len(self.items) + 1,
                                 f"at most {MAX_OVERLAYS} (remove one first)")
            text = check_name(name, self.names())
        except InputError as exc:
            self.error = str(exc)
            return self.error
        used = {o["color"] for o in self.items}
        color = next(c for c in COLORS if c not in used)
        self.error = ""
        self.items = [*self.items, {"name": text, "color": color,
                                    "config": dict(state.config),
                                    "settings": state.settings()}]
        return None

    def restore(self, entries, settings: dict | None = None) -> None:
        """The overlays [(name, configuration)] of a link (checked by
        :func:`app.state.parse_overlay_query`), colours in order."""
        self.error = ""
        items = [{"name": n, "color": c, "config": dict(cfg), "settings": dict(settings or {})}
                 for (n, cfg), c in zip(list(entries)[:MAX_OVERLAYS], COLORS)]
        if self.entries() != [(o["name"], o["config"]) for o in items]:
            self.items = items

    def entries(self) -> list:
        """[(name, configuration)] of the overlays (what a link carries)."""
        return [(o["name"], dict(o["config"])) for o in self.items]

    def remove(self, name) -> None:
        self.error = ""
        self.items = [o for o in self.items if o["name"] != name]

    def clear(self) -> None:
        self.error = ""
        self.items = []

    def snapshot(self) -> tuple:
        """Hashable (name, colour, frozen configuration) of every overlay."""
        return tuple((o["name"], o["color"], freeze(o["config"])) for o in self.items)


# --- drawing (compute thread) ----------------------------------------------------------
def _curve(x, y, kdim, vdim, name, color):
    from . import views

    return views._el(views.hv.Curve, (x, y), [kdim], [vdim], name, color=color,
                     line_dash=_DASH, line_width=1.5, tools=["hover"])


def _vdim(panel, default: str) -> str:
    """The value dimension of a drawn panel's first element (so overlays share its axis)."""
    try:
        return panel.values()[0].vdims[0].name
    except (AttributeError, IndexError):
        return default


def _with(panel, extra: list, widen: bool = False):
    """``panel`` (an Overlay) with ``extra`` elements; its explicit y limits widened to
    the new curves' finite values (``widen``)."""
    import holoviews as hv

    if not extra:
        return panel
    items = list(panel.values()) if isinstance(panel, hv.Overlay) else [panel]
    out = panel.clone(items + extra) if isinstance(panel, hv.Overlay) else hv.Overlay(
        items + extra)
    if widen:
        lim = hv.Store.lookup_options("bokeh", panel, "plot").kwargs.get("ylim")
        vals = np.concatenate([np.asarray(e.dimension_values(1), float) for e in extra])
        vals = vals[np.isfinite(vals)]
        if lim is not None and vals.size:
            lo, hi = min(lim[0], float(vals.min())), max(lim[1], float(vals.max()))
            if (lo, hi) != tuple(lim):
                out = out.opts(ylim=(lo, hi))
    return out


def extend(view: str, obj, snap: Mapping[str, Any]):
    """The view ``obj`` with every overlay of ``snap["overlays"]`` drawn over it, its
    legends fitted to their panels (:func:`app.views.fit_legends`: each overlay is one
    more entry)."""
    from . import views

    obj = _extend(view, obj, snap)
    return obj if obj is None else views.fit_legends(obj)


def _extend(view: str, obj, snap: Mapping[str, Any]):
    from . import compute, points, views

    ovs = snap.get("overlays") or ()
    if obj is None or not ovs or view not in ("Dispersion", "Mobility", "Decay",
                                              "Wave shapes", "Noise"):
        return obj
    if view == "Dispersion":
        return _dispersion(obj, snap, ovs)
    if view == "Wave shapes":
        return _shapes(obj, snap, ovs)
    panels = list(obj.values())
    extra: list[list] = [[] for _ in panels]
    grid = snap["grid"]
    widen = [False] * len(panels)
    if view == "Mobility":
        specs = points.split(snap["points"])
        q = snap["quantity"]
        ylab = points.y_label(q)
        for i, spec in enumerate(specs):
            if 2 * i + 1 >= len(panels):
                break
            for name, color, key in ovs:
                r = compute.mobility(key, grid, spec, "coupled", q)
                extra[2 * i].append(_curve(r["frequency"], views.db(r["total"]),
                                           "Frequency (Hz)", ylab, name, color))
                extra[2 * i + 1].append(_curve(r["frequency"],
                                               np.degrees(np.angle(r["total"])),
                                               "Frequency (Hz)", "Phase (deg)", name, color))
            widen[2 * i] = True
    elif view == "Decay":
        for j, direction in enumerate(("vertical", "lateral"), start=1):
            if j >= len(panels):
                break
            ylab = _vdim(panels[j], "Decay rate (dB/m)")
            for name, color, key in ovs:
                t = compute.tdr(key, direction)
                extra[j].append(_curve(t["frequency_hz"], t["decay_db_per_m"],
                                       "Frequency (Hz)", ylab, name, color))
    elif view == "Noise":  # the total SPL as the view draws it (bands, A-weighted or not)
        ylab = _vdim(panels[0], "SPL (dB)")
        for name, color, key in ovs:
            res = compute.noise(key)
            f = np.asarray(res.frequency, float)
            v = np.asarray(res.spl_db["total"], float)
            if snap.get("a_weighted"):
                v = v + a_weighting_db(f)
            v = np.where(np.isfinite(v), v, np.nan)
            extra[0].append(_curve(*views.band_steps(f, v), "Frequency (Hz)", ylab, name,
                                   color))
    new = [_with(p, e, w) for p, e, w in zip(panels, extra, widen)]
    return views.column(new)


def _curve_vdim(panel, default: str) -> str:
    """The value dimension of a panel's first curve (a periodic panel starts with its
    stop-band rectangles)."""
    import holoviews as hv

    for el in (panel.values() if isinstance(panel, hv.Overlay) else [panel]):
        if isinstance(el, hv.Curve):
            return el.vdims[0].name
    return default


def _dispersion(obj, snap, ovs):
    """Every overlay's wavenumbers (Re, -Im: of the Bloch waves, unfolded, on periodic
    supports) dash-dotted in its colour, all its waves under one legend entry (its name)."""
    from . import periodic_view, views

    panels = list(obj.values())
    extra: list[list] = [[] for _ in panels]
    for name, color, key in ovs:
        f, _labels, re_, im = periodic_view._wavenumbers(periodic_view._sets(key,
                                                                             snap["grid"]))
        for i, vals in enumerate((re_, im)[:len(panels)]):
            ylab = _curve_vdim(panels[i], ("Re ξ (rad/m)", "−Im ξ (rad/m)")[i])
            for j in range(vals.shape[1]):
                y = np.where(vals[:, j] > 1e-6, vals[:, j], np.nan)  # log axis: gaps
                extra[i].append(_curve(f, y, "Frequency (Hz)", ylab, name, color))
    return views.column([_with(p, e) for p, e in zip(panels, extra)])


def shape_sets(key, frequency: float) -> dict:
    """The wave shapes a configuration's Wave shapes view draws (Bloch waves on periodic
    supports)."""
    from . import compute, compute_extra

    return compute_extra.bloch_shapes(key, frequency) if compute_extra.periodic(key) else \
        compute.shapes(key, frequency)


def _shapes(obj, snap, ovs):
    """In each wave's panel, every overlay's outline displaced by the same wave (same
    name) at the view's phase and scale, dash-dotted in its colour; waves an overlay
    does not have are left out. Drawn before this track's own displaced outline and the
    reference's (:func:`app.animation.tag_sources` finds each path by its place and
    label, so Play moves the overlays too)."""
    import holoviews as hv

    from . import views

    f = round(snap["shape_frequency"], 6)
    mine = shape_sets(snap["key"], f)
    theirs = [(name, color, shape_sets(key, f)) for name, color, key in ovs]
    phase = np.radians(snap.get("phase", 0.0))
    scale = snap.get("shape_scale", 1.0)
    closed = lambda a: np.append(a, a[:1])  # noqa: E731
    panels = list(obj.values())
    out = []
    for j, p in enumerate(panels):
        lab = mine["labels"][j] if j < len(mine["labels"]) else None
        items = list(p.values()) if isinstance(p, hv.Overlay) else [p]
        extra = []
        for name, color, s in theirs:
            if lab not in s["labels"]:
                continue
            u = s["u"][s["labels"].index(lab)]
            k = scale * 0.15 * float(np.ptp(s["y"])) / (float(np.max(np.abs(u))) or 1.0)
            d = np.real(u * np.exp(1j * phase))
            extra.append(views._el(hv.Path, [(closed(s["z"] + k * d[:, 1]),
                                              closed(-(s["y"] + k * d[:, 0])))],
                                   ["x", "y"], [], name, color=color, line_dash=_DASH,
                                   line_width=1.5, line_join="round"))
        # after the undeformed outline (and the reference, which the animation names
        # by its place before the last path), before this track's displaced outline
        at = len(items) - 1
        # no legend in a 230 px panel (it would cover the rail): the colours are the
        # overlays' own in every view, named in the table under the views
        out.append(p.clone(items[:1] + extra + items[1:at] + items[at:]).opts(
            show_legend=False) if extra else p)
    return hv.Layout(out).cols(4).opts(title=obj.opts.get().kwargs.get("title", ""))


# --- the difference table ----------------------------------------------------------------
def _dba(key) -> dict:
    from . import compute

    if not compute.noise_available():
        return {}
    try:
        res = compute.noise(key)
    except Exception:  # a configuration the noise chain refuses: no levels, no failure
        return {}
    return {c: float(v) for c, v in res.overall_dba.items()
            if c in ("total", "rail", "sleeper", "wheel")}


def _cutons(key) -> dict:
    from . import compute

    c = compute.cuton(key)
    out: dict = {}
    for f, lab in zip(c["frequency_hz"], c["wave"]):
        out.setdefault(str(lab), float(f))
    return out


def _num(v: float | None, fmt: str, ref: float | None = None) -> str:
    if v is None or not math.isfinite(v):
        return "–"
    s = format(v, fmt)
    if ref is not None and math.isfinite(ref):
        s += f" ({v - ref:+{fmt}})"
    return s


def table_rows(current: Mapping[str, Any], ovs) -> tuple[list[str], list[list[str]]]:
    """(header, rows) of the difference table: the current configuration, then each
    overlay (its value and, for levels and cut-ons, its difference from the current)."""
    cur_key = freeze(current)
    header = ["", "current"] + [name for name, _, _ in ovs]
    cfgs = [dict(key) for _, _, key in ovs]
    keys = list(dict.fromkeys(k for c in cfgs for k in [*c, *current]
                              if c.get(k) != current.get(k)))
    rows = [[k, display(k, current.get(k))] + [display(k, c.get(k)) for c in cfgs]
            for k in keys]
    levels = [_dba(cur_key)] + [_dba(key) for _, _, key in ovs]
    for comp in ("total", "rail", "sleeper", "wheel"):
        vals = [lv.get(comp) for lv in levels]
        if not any(v is not None and math.isfinite(v) for v in vals):
            continue
        rows.append([f"overall {comp} dB(A)", _num(vals[0], ".1f")] +
                    [_num(v, ".1f", vals[0]) for v in vals[1:]])
    cuts = [_cutons(cur_key)] + [_cutons(key) for _, _, key in ovs]
    for wave in dict.fromkeys(w for c in cuts for w in c):
        vals = [c.get(wave) for c in cuts]
        rows.append([f"cut-on {wave} (Hz)", _num(vals[0], ".1f")] +
                    [_num(v, ".1f", vals[0]) for v in vals[1:]])
    return header, rows


def table_html(current: Mapping[str, Any], ovs) -> str:
    if not ovs:
        return ""
    header, rows = table_rows(current, ovs)
    colours = safe.esc(", ".join(f"{name} {_COLOR_NAMES.get(c, c)}" for name, c, _ in ovs))
    return ("<p><b>Named overlays</b> (dash-dotted in their colours on every view: "
            f"{colours}; differences from the current configuration in brackets)</p>" + safe.table(header, rows, css="rm-table "
                                                          "rm-overlay-diff"))
