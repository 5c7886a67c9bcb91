"""Dashboard views of periodic track, ISO 3095 margins and wheel modes (HoloViews, no physics).

:func:`build` draws the Dispersion, Mobility, Decay and Wave-shape views of a
track on periodic supports (Bloch waves, stop bands shaded, pinned-pinned
marked, a table of the continuous-equivalent cut-ons beside the stop bands; mobility
with the load at mid-span, above a sleeper and at the contact position); :func:`extend`
adds to the views of any track the ISO 3095 margins and the wave-method decay beside
EN 15461 (Decay) and the wheel's natural frequencies and share of the A-weighted level
(Noise). Data come from
:mod:`app.compute` and :mod:`app.compute_extra`; the elements are styled
through the template cache of :mod:`app.views`, and every element a view can
hold is always present (empty when there is nothing to mark), so a slider step
keeps the view's structure and updates in place.
"""

from __future__ import annotations

import math

import holoviews as hv
import numpy as np

from . import compute, compute_extra, safe, views
from .views import _c, _curve, _el, db

__all__ = ["build", "extend", "bloch_dispersion_plot", "cuton_html", "periodic_mobility_plot",
           "margin_plot", "add_wave_decay", "add_wheel_modes", "GROUP_COLORS", "FAMILY_COLORS",
           "POSITION_COLORS"]

_H = views._H
_SHORT = {"vertical": "vert.", "lateral": "lat."}
GROUP_COLORS = {"vertical": "#1f77b4", "lateral": "#d62728"}
FAMILY_COLORS = {"axial": "#8c564b", "radial": "#9467bd", "circumferential": "#7f7f7f"}
POSITION_COLORS = {"mid-span": "#000000", "above sleeper": "#2ca02c",
                   "contact position": "#1f77b4"}
FAIL_COLOR = "#d62728"
#: the half-width of a one-third-octave band in log frequency (band edges f 2^(+-1/6))
_HALF_BAND = 2 ** (1 / 6)
F, DRATE, MARGIN = "Frequency (Hz)", "Decay rate (dB/m)", "ISO 3095 margin (dB/m)"


def _plot_opts(ov) -> dict:
    return dict(hv.Store.lookup_options("bokeh", ov, "plot").kwargs)


def _extent(values, log: bool) -> tuple[float, float]:
    v = np.concatenate([np.ravel(np.asarray(x, dtype=float)) for x in values] or [[]])
    v = v[np.isfinite(v) & ((v > 0) if log else True)]
    if v.size == 0:
        return (1e-3, 1.0) if log else (-1.0, 1.0)
    return float(v.min()), float(v.max())


def _rects(spans, y0, y1, label, color, alpha=0.15):
    data = [(a, y0, b, y1) for a, b in spans]
    return _el(hv.Rectangles, data, ["x0", "y0", "x1", "y1"], [], label, fill_color=color,
               fill_alpha=alpha, line_alpha=0.0, show_legend=True)


def _vsegs(xs, y0, y1, label, color, dash="dashed", extra=None):
    data = {"x0": np.asarray(xs, dtype=float), "y0": np.full(len(xs), y0),
            "x1": np.asarray(xs, dtype=float), "y1": np.full(len(xs), y1)}
    vd = []
    for k, v in (extra or {}).items():
        data[k] = np.asarray(v)
        vd.append(k)
    return _el(hv.Segments, data, ["x0", "y0", "x1", "y1"], vd, label, color=color,
               line_dash=dash, line_width=1.5, tools=["hover"] if vd else [])


# --- Dispersion ---------------------------------------------------------------------------
def _wavenumbers(sets):
    """(frequency, labels, |Re| (unfolded for Bloch waves), -Im) of a BlochSolution or a
    WaveSet, rad/m."""
    if hasattr(sets, "unfolded_wavenumber"):
        return (sets.frequency, sets.labels, np.abs(sets.unfolded_wavenumber()),
                -sets.wavenumber.imag)
    return sets.frequency, sets.labels, np.abs(sets.xi.real), -sets.xi.imag


def bloch_dispersion_plot(sol, bands, ref=None) -> hv.Layout:
    """Bloch wavenumbers (Re unfolded, -Im) against frequency with the undamped track's
    stop bands shaded per set (vertical/axial, lateral/torsional) and its pinned-pinned
    frequencies marked; the zone edge k = pi/d dotted on the Re panel."""
    d = sol.spacing
    f, labels, re, im = _wavenumbers(sol)
    pp = bands.pinned_pinned
    pp_text = ", ".join(f"{_SHORT[g]} {pp[g]:.0f} Hz" for g in ("vertical", "lateral") if g in pp)
    panels = []
    for part, name, vals in (("real", "Re k (rad/m, unfolded)", re),
                             ("imag", "−Im k (rad/m)", im)):
        items, data = [], []
        for sets, dashed in ((sol, False), (ref, True)):
            if sets is None:
                continue
            ff, labs, rr, ii = _wavenumbers(sets)
            v = rr if part == "real" else ii
            for j, lab in enumerate(labs):
                y = np.where(v[:, j] > 1e-6, v[:, j], np.nan)
                data.append(y)
                items.append(_curve(ff, y, F, name, f"{lab} (ref)" if dashed else lab,
                                    _c(lab), dashed))
        lo, hi = _extent(data, log=True)
        shade = []
        for g in ("vertical", "lateral"):
            spans = [(b.lower, b.upper) for b in bands.stop_bands
                     if b.group == g and f[0] <= b.upper and b.lower <= f[-1]]
            shade.append(_rects(spans, lo, hi, f"stop band ({g})", GROUP_COLORS[g]))
        marks = [_vsegs([pp[g]] if g in pp and f[0] <= pp[g] <= f[-1] else [], lo, hi,
                        f"pinned-pinned ({g})", GROUP_COLORS[g]) for g in ("vertical",
                                                                            "lateral")]
        extra = []
        if part == "real":
            extra = [hv.HLine(math.pi / d).opts(color="#555555", line_dash="dotted",
                                                line_width=1)]
        title = ("Bloch Re k, unfolded (k = π/d dotted)" if part == "real"
                 else f"Bloch −Im k; pinned-pinned {pp_text or 'none below 5 kHz'}")
        panels.append(views.overlay(shade + items + marks + extra, 
            framewise=True, logx=True, logy=True, responsive=True, height=_H,
            legend_position="right", xlabel=F, ylabel=name, title=title))
    return views.column(panels)


#: rows of app.compute.cuton on periodic track that are not cut-ons of the smeared track
_BAND_ROWS = ("pinned-pinned:", "stop-band:")
_KD = {"pi": "π", "0": "0"}


def cuton_html(cut: dict, bands, grid: tuple) -> str:
    """The Dispersion view's table on periodic track, four labelled rows: the cut-ons of
    the continuous equivalent (the supports smeared per metre: the same cut-ons as the
    continuous track, railmodel ``cuton``'s first rows), the Bloch waves' own cut-ons (a
    wave's lowest band edge when it opens a pass band), the undamped track's stop bands
    (lower-upper, the Bloch wavenumber kd at their edges) and the pinned-pinned
    frequencies. A frequency outside the view's grid says so."""
    lo, hi = grid[0], grid[1]

    def where(*fs) -> str:
        return "" if all(lo <= f <= hi for f in fs) else " (off the plot)"

    smeared = sorted((float(f), str(w)) for f, w in zip(cut["frequency_hz"], cut["wave"])
                     if not str(w).startswith(_BAND_ROWS))
    # a wave whose lowest band edge opens a pass band cuts on there (below it no Bloch
    # wave of that name propagates)
    first: dict = {}
    for e in sorted(bands.edges, key=lambda e: e.frequency):
        first.setdefault(e.wave, e)
    bloch = sorted((e.frequency, w) for w, e in first.items() if e.opening)
    rows = [("cut-on, continuous equivalent (supports smeared per metre)",
             [f"<b>{safe.esc(w)}</b> {f:.4g} Hz{where(f)}" for f, w in smeared]
             or ["none (free rail or no support resonance)"]),
            ("cut-on on the periodic supports (first pass band opens, 20 Hz – 5 kHz)",
             [f"<b>{safe.esc(w)}</b> {f:.4g} Hz{where(f)}" for f, w in bloch]
             or ["none between 20 Hz and 5 kHz"]),
            ("stop bands, periodic supports (undamped track)",
             [f"<b>{safe.esc(b.group)} kd={_KD.get(b.kd, safe.esc(b.kd))}</b> "
              f"{b.lower:.4g}–{b.upper:.4g} Hz{where(b.lower, b.upper)}"
              for b in sorted(bands.stop_bands, key=lambda b: b.lower)]
             or ["none between 20 Hz and 5 kHz"]),
            ("pinned-pinned", [f"<b>{safe.esc(g)}</b> {f:.4g} Hz{where(f)}"
                               for g, f in sorted(bands.pinned_pinned.items(),
                                                  key=lambda x: x[1])]
             or ["none below 5 kHz"])]
    # one cell per row: its entries wrap within the view's width
    body = "".join(f"<tr><th>{safe.esc(head)}</th><td>"
                   + " · ".join(f'<span style="white-space: nowrap">{c}</span>'
                                for c in cells) + "</td></tr>" for head, cells in rows)
    return f'<table class="rm-table rm-cuton-table rm-cuton-periodic">{body}</table>'


# --- Mobility -----------------------------------------------------------------------------
def periodic_mobility_plot(results: dict, positions: dict, ref: dict | None = None
                           ) -> hv.Layout:
    """|Y| (dB re 1 m/(s N)) and phase per mobility, one curve per load position
    (mid-span, above sleeper, contact position); ``ref`` (name -> {"frequency",
    "total"}) dashed."""
    panels = []
    x = positions.get("contact position")
    where = "" if x is None else f"; contact position {x:.3g} m"
    mag_name = "|Y| (dB re 1 m/(s N))"
    for name, r in results.items():
        f = r["frequency"]
        mag, ph, vals = [], [], []
        for lab, v in r["curves"].items():
            color = POSITION_COLORS.get(lab, "#7f7f7f")
            mag.append(_curve(f, db(v), F, mag_name, lab, color))
            ph.append(_curve(f, np.degrees(np.angle(v)), F, "Phase (deg)", lab, color))
            vals.append(db(v))
        if ref and name in ref:
            rr = ref[name]
            mag.append(_curve(rr["frequency"], db(rr["total"]), F, mag_name, "reference",
                              "#555555", dashed=True))
            ph.append(_curve(rr["frequency"], np.degrees(np.angle(rr["total"])), F,
                             "Phase (deg)", "reference", "#555555", dashed=True))
            vals.append(db(rr["total"]))
        lo, hi = _extent(vals, log=False)
        pad = 0.1 * max(hi - lo, 1.0)
        panels.append(views.overlay(mag, 
            framewise=True, logx=True, responsive=True, height=260, ylim=(lo - pad, hi + pad),
            legend_position="right", xlabel=F, ylabel=mag_name,
            title=f"Mobility, {name}{where}"))
        panels.append(views.overlay(ph, framewise=True, logx=True, responsive=True, height=160,
                                          ylim=(-180, 180), show_legend=False, xlabel=F,
                                          ylabel="Phase (deg)", title=""))
    return views.column(panels)


# --- Decay --------------------------------------------------------------------------------
def add_wave_decay(layout: hv.Layout, margins: dict) -> hv.Layout:
    """The decay view with the wave method's band decay beside EN 15461 in each
    direction's panel (found by its title) and one ISO 3095 margin panel per direction."""
    panels = list(layout.values())
    out = []
    for p in panels:
        opts = _plot_opts(p) if isinstance(p, hv.Overlay) else {}
        title = str(opts.get("title", ""))
        hit = [d for d in margins if "EN 15461" in title and d in title]
        if hit:
            m = margins[hit[0]]["wave"]
            wave = {"vertical": "i", "lateral": "I"}[hit[0]]
            extra = [_curve(m["frequency_hz"], m["decay_db_per_m"], F, DRATE,
                            f"wave {wave} (band mean)", "#ff7f0e", interpolation="linear"),
                     _el(hv.Scatter, (m["frequency_hz"], m["decay_db_per_m"]), [F], [DRATE],
                         f"wave {wave} (band mean)", color="#ff7f0e", marker="square",
                         size=5, tools=["hover"])]
            p = views.overlay(list(p.values()) + extra, **opts)
        out.append(p)
    out += [margin_plot(d, margins[d]) for d in margins]
    return views.column(out)


def margin_plot(direction: str, tables: dict) -> hv.Overlay:
    """ISO 3095 margin (decay - limit, dB/m) per band for each method; bands where a
    method fails are shaded red and its failing points drawn red."""
    items, vals = [], [np.zeros(1)]
    for m in tables.values():
        vals.append(m["margin_db_per_m"])
    lo, hi = _extent(vals, log=False)
    pad = 0.1 * max(hi - lo, 1.0)
    lo, hi = lo - pad, hi + pad
    fails = {}
    for meth, m in tables.items():
        bad = ~np.asarray(m["pass"], dtype=bool)
        fails[meth] = np.asarray(m["frequency_hz"])[bad]
    failing = sorted(set(np.concatenate(list(fails.values())).tolist()))
    items.append(_rects([(x / _HALF_BAND, x * _HALF_BAND) for x in failing], lo, hi,
                        "failing band", FAIL_COLOR, alpha=0.12))
    items.append(hv.HLine(0.0).opts(color="#000000", line_width=1))
    style = {"en15461": ("#1f77b4", "circle"), "wave": ("#ff7f0e", "square")}
    for meth, m in tables.items():
        color, marker = style[meth]
        name = compute_extra.ISO_METHODS[meth]
        f, mg = np.asarray(m["frequency_hz"]), np.asarray(m["margin_db_per_m"])
        bad = ~np.asarray(m["pass"], dtype=bool)
        items.append(_curve(f, mg, F, MARGIN, name, color, interpolation="linear", width=1))
        items.append(_el(hv.Scatter, (f, mg), [F], [MARGIN], name, color=color,
                         marker=marker, size=6, tools=["hover"]))
        items.append(_el(hv.Scatter, (f[bad], mg[bad]), [F], [MARGIN], f"fails ({name})",
                         color=FAIL_COLOR, marker=marker, size=9, tools=["hover"]))

    nb = len(next(iter(tables.values()))["frequency_hz"])
    title = (f"ISO 3095 {direction} margin: fails EN 15461 {len(fails.get('en15461', []))}, "
             f"wave {len(fails.get('wave', []))} of {nb} bands")
    # stretched and ticked as the decay panels beside it (octave labels, third-octave minor)
    return views.overlay(items, framewise=True, logx=True, responsive=True, height=_H,
                                  ylim=(lo, hi), xlim=(200.0, 6300.0),
                                  **views._log_ticks(200.0, 6300.0),
                                  legend_position="right", xlabel=F,
                                  ylabel=MARGIN, title=title)


# --- Noise --------------------------------------------------------------------------------
def add_wheel_modes(layout: hv.Layout, modes: dict | None, share: dict | None) -> hv.Layout:
    """The noise view with the wheel's natural frequencies marked on the SPL panel (one
    line per mode, coloured by family, hover: n nodal diameters, nodal circles) and the
    wheel's share of the A-weighted total in its title."""
    panels = list(layout.values())
    if not panels or not isinstance(panels[0], hv.Overlay):
        return layout
    spl = panels[0]
    opts = _plot_opts(spl)
    vals = [el.dimension_values(1) for el in spl.values() if isinstance(el, hv.Curve)]
    lo, hi = _extent(vals, log=False)
    top = hi + 0.12 * max(hi - lo, 1.0)  # the modes as ticks above the spectra
    items = list(spl.values())
    if modes is not None:
        for fam, color in FAMILY_COLORS.items():
            sel = modes["family"] == fam
            items.append(_vsegs(modes["frequency"][sel], hi + 0.02 * max(hi - lo, 1.0), top,
                                f"wheel mode ({fam})", color, dash="solid",
                                extra={"n": modes["n"][sel],
                                       "nodal_circles": modes["nodal_circles"][sel]}))
    title = str(opts.get("title", "")).split(" (wheel model")[0]
    if share is not None:
        title += f"; wheel {100 * share['share']:.0f} % of the dB(A) total"
    if modes is not None:
        title += f"; {len(modes['frequency'])} wheel modes (top)"
    opts["title"] = title
    panels[0] = views.overlay(items, **opts)
    return views.column(panels)


def share_html(share: dict | None) -> str:
    if share is None:
        return ""
    return safe.para(
        f"Wheel share of the total A-weighted pass-by level: {100 * share['share']:.1f} % "
        f"(wheel {share['wheel']:.1f} dB(A) of {share['total']:.1f} dB(A); without the "
        f"wheel {share['without']:.1f} dB(A))")


# --- the views ----------------------------------------------------------------------------
def _sets(key, grid):
    """Bloch waves of a periodic configuration, else the free waves (the reference of a
    periodic view may be continuous and the other way round)."""
    return compute_extra.bloch(key, grid) if compute_extra.periodic(key) else \
        compute.waves(key, grid)


def _ref_mobility(rkey, grid) -> dict:
    if compute_extra.periodic(rkey):
        out = {}
        for m in compute.MOBILITIES:
            r = compute_extra.periodic_mobility(rkey, grid, m)
            out[m] = {"frequency": r["frequency"], "total": r["curves"]["mid-span"]}
        return out
    return {m: compute.mobility(rkey, grid, m) for m in compute.MOBILITIES}


def build(name: str, snap: dict):
    """(HoloViews object, texts) of a view of a periodic track, or None (not periodic, or
    a view drawn by the dashboard's own builder)."""
    key, grid, rkey = snap["key"], snap["grid"], snap["rkey"]
    if not compute_extra.periodic(key):
        return None
    texts: dict = {}
    if name == "Dispersion":
        ref = None if rkey is None else _sets(rkey, grid)
        texts["cuton_info"] = cuton_html(compute.cuton(key), compute_extra.bands(key), grid)
        return bloch_dispersion_plot(compute_extra.bloch(key, grid),
                                     compute_extra.bands(key), ref), texts
    if name == "Mobility":
        res = {m: compute_extra.periodic_mobility(key, grid, m) for m in compute.MOBILITIES}
        ref = None if rkey is None else _ref_mobility(rkey, grid)
        return periodic_mobility_plot(res, compute_extra.load_positions(key), ref), texts
    if name == "Decay":
        tdr = {d: compute.tdr(key, d) for d in ("vertical", "lateral")}
        lim = {d: compute.iso_limits(d) for d in ("vertical", "lateral")}
        refd = None if rkey is None else {
            "waves": _sets(rkey, grid),
            "tdr": {d: compute.tdr(rkey, d) for d in ("vertical", "lateral")}}
        obj = views.decay_plot(compute_extra.bloch(key, grid), tdr, lim, refd,
                               snap["measured"])
        return extend(name, snap, obj, texts)
    if name == "Wave shapes":
        f = round(snap["shape_frequency"], 6)
        s = compute_extra.bloch_shapes(key, f)
        rs = None
        if rkey is not None:
            rs = compute_extra.bloch_shapes(rkey, f) if compute_extra.periodic(rkey) else \
                compute.shapes(rkey, f)
        texts["shape_info"] = safe.para(f"Bloch wave shapes at {s['frequency']:.4g} Hz; "
                                        f"{s['caption']}")
        return views.shapes_plot(s, snap["shape_scale"], np.radians(snap["phase"]), rs), texts
    return None


def extend(name: str, snap: dict, obj, texts: dict, data: dict | None = None):
    """The dashboard's own view with the ISO 3095 margins (Decay) or the wheel modes and
    share (Noise) added; other views unchanged. ``data``: the view's compute results
    (:func:`app.compute.view_data`), whose noise result is used rather than computed
    again here (the drawing thread of the server, when a compute process made it)."""
    key = snap["key"]
    if obj is None:
        return obj, texts
    if name == "Decay":
        margins = {d: compute_extra.iso_margins(key, d) for d in ("vertical", "lateral")}
        return add_wave_decay(obj, margins), texts
    if name == "Noise" and compute.noise_available():
        res = (data or {}).get("res") or compute.noise(key)
        share = compute_extra.wheel_share(res.overall_dba)
        obj = add_wheel_modes(obj, compute_extra.wheel_modes(key), share)
        texts = dict(texts)
        texts["noise_info"] = texts.get("noise_info", "") + share_html(share)
        return obj, texts
    return obj, texts
