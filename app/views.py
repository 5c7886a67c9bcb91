"""HoloViews builders of the dashboard's plots from compute-stage results.

Each ``*_plot`` function takes results (and optionally the pinned reference's
results, drawn dashed) and returns a HoloViews object; none computes physics.
"""

from __future__ import annotations

import functools

import numpy as np
import holoviews as hv

from .points import y_label

__all__ = ["COLORS", "dispersion_plot", "mobility_plot", "decay_plot", "shapes_plot",
           "noise_plot", "db", "fit_legends", "legend_entries"]

hv.extension("bokeh", logo=False)
# canvas, not WebGL (HoloViews' default): the curves have hundreds of points, and a browser
# without a GPU (headless, a virtual machine, a remote desktop) renders WebGL in software and
# copies each glyph's frame back (drawImage): there the Noise view's first draw after the
# other views took 12.6 s of the page's main thread, 7.0 s on canvas (CPU profile)
hv.renderer("bokeh").webgl = False

COLORS = {"i": "#1f77b4", "Ve": "#17becf", "iii": "#2ca02c", "I": "#d62728", "II": "#9467bd",
          "Le": "#ff7f0e", "W": "#8c564b", "total": "#000000", "rail": "#1f77b4",
          "sleeper": "#2ca02c", "wheel": "#d62728", "rail_vertical": "#17becf",
          "rail_lateral": "#ff7f0e"}
_W, _H = 620, 300
#: per-wave terms more than this far below the total are drawn as gaps (dB)
PER_WAVE_FLOOR_DB = 60.0
#: a mobility axis spans the total from this far below its minimum to 10 dB above its
#: maximum (dB); per-wave terms are seen within it, never set it
AXIS_BELOW_TOTAL_DB = 40.0


def _c(label: str) -> str:
    return COLORS.get(label, "#7f7f7f")


def db(v) -> np.ndarray:
    """|v| in dB re 1 (mobility: re 1 m/(s N))."""
    return 20 * np.log10(np.maximum(np.abs(v), 1e-300))


#: styled empty elements by (type, dimensions, label, options): a view rebuilt on every
#: slider step clones them with new data, which keeps their options (HoloViews
#: stores options by element id), instead of paying ``.opts`` for every element.
_TEMPLATES: dict = {}


def _styled(key: tuple, make, data, opts: dict, **clone):
    """``make().opts(**opts)`` built once per ``key`` and ``opts``, cloned with ``data``
    (and ``clone``'s overrides)."""
    key = key + tuple(sorted((k, tuple(v) if isinstance(v, list) else v)
                             for k, v in opts.items()))
    tpl = _TEMPLATES.get(key)
    if tpl is None:
        if len(_TEMPLATES) > 2000:
            _TEMPLATES.clear()
        tpl = _TEMPLATES[key] = make().opts(**opts)
    return tpl.clone(data, **clone)


def _el(cls, data, kdims, vdims, label="", datatype=None, **opts):
    """``cls(data, kdims, vdims, label=label).opts(**opts)``, through the template cache
    (``datatype``: HoloViews' data interfaces to try, e.g. ``["array"]`` for numbers)."""
    return _styled((cls, tuple(kdims), tuple(vdims), label),
                   lambda: cls([], kdims=list(kdims), vdims=list(vdims), label=label),
                   data, opts, **({} if datatype is None else {"datatype": datatype}))


def _frozen(v):
    """A hashable stand-in of an option value (lists and dicts of hashables)."""
    if isinstance(v, (list, tuple)):
        return (type(v).__name__, tuple(_frozen(x) for x in v))
    if isinstance(v, dict):
        return ("dict", tuple(sorted((k, _frozen(x)) for k, x in v.items())))
    return v


_OVERLAYS: dict = {}


def overlay(items, **opts) -> hv.Overlay:
    """``hv.Overlay(items).opts(**opts)`` through a template per set of options: ``.opts``
    on an overlay walks every element's options (about 60 ms for a dispersion panel),
    a clone of a styled empty overlay keeps its options by id (about 6 ms)."""
    try:
        key = _frozen(opts)
        hash(key)
    except TypeError:  # an unhashable option value: the plain way
        return hv.Overlay(items).opts(**opts)
    tpl = _OVERLAYS.get(key)
    if tpl is None:
        if len(_OVERLAYS) > 500:
            _OVERLAYS.clear()
        tpl = _OVERLAYS[key] = hv.Overlay([]).opts(**opts)
    return tpl.clone(items)


_LAYOUT = None


def column(panels) -> hv.Layout:
    """``hv.Layout(panels).cols(1).opts(shared_axes=False)`` (each panel its own axes)
    through a styled empty layout: ``.opts`` on a layout walks every element of every
    panel (about a third of a dispersion view's drawing)."""
    global _LAYOUT
    if _LAYOUT is None:
        _LAYOUT = hv.Layout([]).opts(shared_axes=False)
    return _LAYOUT.clone(list(panels)).cols(1)


#: numeric (x, y) data: HoloViews' array interface (the default tries pandas first, twice
#: the time of a 400-point curve)
_NUMERIC = ["array"]


def _curve(x, y, kdim, vdim, label, color, dashed=False, width=2, dash=None, **extra):
    # round joins: Bokeh's default miter join draws a hair-like spike at every tiny
    # zig-zag (rounding noise) of a nearly flat curve
    return _el(hv.Curve, (x, y), [kdim], [vdim], label, datatype=_NUMERIC, color=color,
               line_dash=dash or ("dashed" if dashed else "solid"), line_join="round",
               line_width=1.5 if dashed else width, tools=["hover"], **extra)


#: legend entry of every curve of the pinned reference (one entry, dashed, not one per wave)
REFERENCE = "reference (dashed)"
#: a legend label's value part follows this separator ("rail: 85.3 dB(A)"); the
#: structure of a view (app.main's in-place updates) is its labels without it
VALUE_SEP = ": "


def base_label(label: str) -> str:
    """A legend label without its value part (see VALUE_SEP)."""
    return label.split(VALUE_SEP)[0]


def wave_color(label: str) -> str:
    """Colour of a wave or cut-on name (two-layer names ``i:2`` take their wave's)."""
    return _c(str(label).split(":")[0])


@functools.lru_cache(maxsize=64)
def _log_ticks(lo: float, hi: float, minor: bool = True):
    """Octave-centre major ticks (63, 125, 250 ... 8k, labelled) and one-third-octave
    minor ticks between ``lo`` and ``hi`` Hz (HoloViews ``xticks`` and a hook)."""
    from railmodel.bands import NOMINAL

    oct_ = [f for f in NOMINAL if lo * 0.98 <= f <= hi * 1.02 and
            any(abs(f - o) < 1e-9 for o in (16, 31.5, 63, 125, 250, 500, 1000, 2000, 4000,
                                             8000, 16000))]
    if len(oct_) < 2:
        return {}
    thirds = [float(f) for f in NOMINAL if lo * 0.98 <= f <= hi * 1.02]
    ticks = [(float(f), f"{f / 1000:g}k" if f >= 1000 else f"{f:g}") for f in oct_]

    def hook(plot, element, _minor=tuple(thirds)):
        tk = plot.state.xaxis[0].ticker
        if hasattr(tk, "minor_ticks"):
            tk.minor_ticks = list(_minor)
    return {"xticks": ticks, "hooks": [hook] if minor else []}


def _vline(x, **opts):
    return _styled((hv.VLine,), lambda: hv.VLine(0.0), x, opts)


#: a cut-on label is given this much room along a log frequency axis (decades: about
#: a 10-character label at 8 pt on a 900 px wide plot of 2.7 decades)
CUTON_LABEL_DECADES = 0.2


def cuton_label_positions(freqs, top: float, sep: float = CUTON_LABEL_DECADES,
                          drop: float = 0.45):
    """y of each cut-on label below ``top`` on a log axis: a label closer than ``sep``
    decades to the last one of a row goes one row lower (``drop`` decades per row)."""
    order = np.argsort(freqs)
    ys = np.empty(len(freqs))
    last: dict = {}  # row -> log10 f of its last label
    for i in order:
        lf = np.log10(freqs[i])
        row = 0
        while row in last and lf - last[row] < sep:
            row += 1
        last[row] = lf
        ys[i] = top * 10 ** (-drop * row)
    return ys


def dispersion_plot(w, cuton: dict, ref=None) -> hv.Layout:
    """Re(xi) and -Im(xi) of every wave against frequency (log axes), cut-ons marked
    and labelled with their names (``i:1``, ``i:2``, ``sleeper:ry`` on two-layer track)."""
    f = w.frequency
    panels = []
    sel = [(float(x), str(lab)) for x, lab in zip(cuton["frequency_hz"], cuton["wave"])
           if f[0] <= x <= f[-1]]
    for part, name in (("real", "Re ξ (rad/m)"), ("imag", "−Im ξ (rad/m)")):
        items, vals = [], []
        for sets, dashed in ((w, False), (ref, True)):
            if sets is None:
                continue
            for j, lab in enumerate(sets.labels):
                xi = sets.xi[:, j]
                v = np.abs(xi.real) if part == "real" else -xi.imag
                v = np.where(v > 1e-6, v, np.nan)
                vals.append(v)
                items.append(_curve(sets.frequency, v, "Frequency (Hz)", name,
                                    REFERENCE if dashed else lab, wave_color(lab), dashed))
        for x, lab in sel:
            items.append(_vline(x, color=wave_color(lab), line_dash="dotted", line_width=1))
        if sel:
            allv = np.concatenate(vals) if vals else np.array([1.0])
            allv = allv[np.isfinite(allv) & (allv > 0)]
            top = float(allv.max()) if allv.size else 1.0
            xs = np.array([x for x, _ in sel])
            ys = cuton_label_positions(xs, top)
            items.append(_el(hv.Labels, (xs * 1.04, ys, [lab for _, lab in sel]),
                             ["Frequency (Hz)", name], ["cut-on"], text_font_size="8pt",
                             text_align="left", text_baseline="top", text_color="#333333"))
        lines = overlay(items, framewise=True,
            logx=True, logy=True, responsive=True, height=_H, legend_position="right",
            title=("Real" if part == "real" else "Imaginary") + " wavenumber"
            + (" (cut-ons dotted, named)" if sel else ""))
        panels.append(lines)
    return column(panels)  # as drawn live (app.main)


#: a legend item's height with the compact spacing below (px: 16 px glyph, 2 px apart)
LEGEND_ITEM_PX = 18
#: a panel's height that is not its frame (title, x axis and its label, px)
_PANEL_CHROME_PX = 90
_COMPACT_LEGEND = {"spacing": 2, "label_height": 16, "glyph_height": 16, "padding": 4,
                   "margin": 4}


def legend_entries(panel) -> int:
    """Legend entries of a drawn panel: its distinct labels (HoloViews groups elements
    of one label in one entry), lines and text marks left out."""
    if not isinstance(panel, hv.Overlay):
        return 0
    labels = [el.label for el in panel.values()
              if el.label and not isinstance(el, (hv.VLine, hv.HLine, hv.Labels))]
    return len(dict.fromkeys(labels))


def fit_legends(layout):
    """A layout whose right-hand legends fit their panels' height: a legend with more
    entries than the frame holds gets compact items and as many columns as it needs
    (else Bokeh draws it past the frame, over the toolbar); a legend of more than 25
    glyphs is kept (HoloViews would hide it)."""
    import math

    for panel in layout.values() if isinstance(layout, hv.Layout) else [layout]:
        n = legend_entries(panel)
        if not n:
            continue
        opts = hv.Store.lookup_options("bokeh", panel, "plot").kwargs
        if opts.get("show_legend") is False or opts.get("legend_position", "right") not in (
                "right", "left"):
            continue
        height = opts.get("height") or _H
        rows = max(3, int((height - _PANEL_CHROME_PX) // LEGEND_ITEM_PX))
        # HoloViews hides a legend over 25 glyphs (legend_limit): the grouped entries of
        # a pinned reference or overlays (one per wave each) stay
        extra = {} if len(panel) <= 25 else {"legend_limit": len(panel) + 1}
        if n * 23 + 20 > height - _PANEL_CHROME_PX:  # Bokeh's default items do not fit
            extra.update(legend_opts=_COMPACT_LEGEND, legend_cols=math.ceil(n / rows))
        if extra:
            panel.opts(**extra)
    return layout


def per_wave_db(total, term) -> np.ndarray:
    """|term| in dB, NaN (a gap) where it is zero or more than PER_WAVE_FLOOR_DB below
    |total| at the same frequency."""
    t, v = db(total), db(term)
    return np.where(np.isfinite(v) & (v >= t - PER_WAVE_FLOOR_DB), v, np.nan)


def mobility_plot(results: dict, ref: dict | None = None, classical: dict | None = None,
                  per_wave: bool = False, quantity: str = "mobility") -> hv.Layout:
    """|Y| in dB re 1 m/(s N) and phase for each mobility (name -> result).

    The magnitude axis is set by the totals (and the overlays' totals); per-wave
    terms are drawn within it, as gaps where negligible (:func:`per_wave_db`).
    ``quantity``: receptance, mobility or accelerance (the results' quantity, dB re 1
    m/N, m/(s N), m/(s^2 N)).
    """
    ylab = y_label(quantity)
    panels = []
    for name, r in results.items():
        f = r["frequency"]
        totals = [db(r["total"])]
        mag = [_curve(f, db(r["total"]), "Frequency (Hz)", ylab,
                      "coupled", "#000000")]
        ph = [_curve(f, np.degrees(np.angle(r["total"])), "Frequency (Hz)", "Phase (deg)",
                     "coupled", "#000000")]
        if per_wave:
            for lab, v in r["per_wave"].items():
                mag.append(_curve(f, per_wave_db(r["total"], v), "Frequency (Hz)",
                                  ylab, lab, _c(lab), width=1))
        if classical and name in classical:
            c = classical[name]
            mag.append(_curve(c["frequency"], db(c["total"]), "Frequency (Hz)",
                              ylab, "Timoshenko", "#e377c2"))
            totals.append(db(c["total"]))
            ph.append(_curve(c["frequency"], np.degrees(np.angle(c["total"])),
                             "Frequency (Hz)", "Phase (deg)", "Timoshenko", "#e377c2"))
        if ref and name in ref:
            rr = ref[name]
            mag.append(_curve(rr["frequency"], db(rr["total"]), "Frequency (Hz)",
                              ylab, REFERENCE, "#555555", dashed=True))
            totals.append(db(rr["total"]))
            ph.append(_curve(rr["frequency"], np.degrees(np.angle(rr["total"])),
                             "Frequency (Hz)", "Phase (deg)", REFERENCE, "#555555",
                             dashed=True))
        vals = np.concatenate(totals)
        vals = vals[np.isfinite(vals) & (vals > -1000)]
        lo, hi = (float(vals.min()), float(vals.max())) if vals.size else (-200.0, 0.0)
        below = AXIS_BELOW_TOTAL_DB if per_wave else 0.1 * max(hi - lo, 1.0)
        ylim = (lo - below, hi + (10.0 if per_wave else 0.1 * max(hi - lo, 1.0)))
        panels.append(overlay(mag, framewise=True, logx=True, responsive=True, height=260,
                                           ylim=ylim, title=f"{quantity.capitalize()}, {name}",
                                           legend_position="right"))
        panels.append(overlay(ph, framewise=True, logx=True, responsive=True, height=160,
                                          ylim=(-180, 180), show_legend=False, title=""))
    return column(panels)  # as drawn live (app.main)


def _log_lim(vals, pad: float = 0.1):
    """(lo, hi) of the positive finite ``vals`` with ``pad`` of their decades either side."""
    v = np.concatenate([np.atleast_1d(np.asarray(a, dtype=float)) for a in vals])
    v = v[np.isfinite(v) & (v > 0)]
    if v.size == 0:
        return None
    lo, hi = np.log10(v.min()), np.log10(v.max())
    span = max(hi - lo, 0.3)
    return (float(10 ** (lo - pad * span)), float(10 ** (hi + pad * span)))


def _decade_ticks(lo: float, hi: float) -> list:
    """1-2-5 ticks between ``lo`` and ``hi`` (a log axis spanning less than two decades
    gets labels at more than its decades)."""
    vals = [m * 10.0 ** e for e in range(-4, 5) for m in (1, 2, 5)]
    return [(v, f"{v:g}") for v in vals if lo <= v <= hi]


def iso_failing(freq, decay, limit_f, limit):
    """Mask of the bands of ``freq`` whose decay rate is below the ISO 3095 limit (the
    limit at a band: its value at that band centre; bands outside the limit's range
    are not judged)."""
    freq, decay = np.asarray(freq, float), np.asarray(decay, float)
    lf, lv = np.asarray(limit_f, float), np.asarray(limit)
    out = np.zeros(freq.shape, bool)
    for k, fk in enumerate(freq):
        m = np.isclose(lf, fk, rtol=0.02)
        if m.any():
            out[k] = decay[k] < float(lv[m][0])
    return out


def decay_plot(w, tdr: dict, limits: dict, ref=None, measured: dict | None = None
               ) -> hv.Layout:
    """Per-wave decay -8.686 Im(xi) and EN 15461 decay rates with ISO 3095 limits.

    Octave-centre ticks with one-third-octave minor ticks; the bands below the
    ISO 3095 limit are marked; DR_min is drawn (and in the legend) when it lies in
    the axis range set by the decay rates and limits (explicit limits: the live view
    and an export show the same range).
    """
    items = []
    for sets, dashed in ((w, False), (ref["waves"] if ref else None, True)):
        if sets is None:
            continue
        for j, lab in enumerate(sets.labels):
            items.append(_curve(sets.frequency, sets.decay_rate[:, j], "Frequency (Hz)",
                                "Decay rate (dB/m)", REFERENCE if dashed else lab,
                                wave_color(lab), dashed))
    f = w.frequency
    per = overlay(items, framewise=True, logx=True, logy=True, responsive=True,
                                 height=_H, title="Per-wave decay rate −8.686 Im ξ",
                                 legend_position="right", **_log_ticks(f[0], f[-1]))
    panels = [per]
    for direction in ("vertical", "lateral"):
        t = tdr[direction]
        fr, dr = np.asarray(t["frequency_hz"], float), np.asarray(t["decay_db_per_m"], float)
        fl, lim = limits[direction]
        dmin = float(t["dr_min_db_per_m"][0])
        its = [_curve(fr, dr, "Frequency (Hz)", "Decay rate (dB/m)", "EN 15461", "#1f77b4",
                      interpolation="linear"),
               _el(hv.Scatter, (fr, dr), ["Frequency (Hz)"], ["Decay rate (dB/m)"],
                   "EN 15461", color="#1f77b4", size=5, tools=["hover"]),
               _curve(fl, lim, "Frequency (Hz)", "Decay rate (dB/m)", "ISO 3095 limit",
                      "#d62728", dashed=True)]
        fail = iso_failing(fr, dr, fl, lim)
        if fail.any():
            its.append(_el(hv.Scatter, (fr[fail], dr[fail]), ["Frequency (Hz)"],
                           ["Decay rate (dB/m)"], "below ISO 3095 limit", color="#d62728",
                           marker="x", size=12, line_width=2, tools=["hover"]))
        shown = [dr, lim]
        if ref:
            rt = ref["tdr"][direction]
            its.append(_curve(rt["frequency_hz"], rt["decay_db_per_m"], "Frequency (Hz)",
                              "Decay rate (dB/m)", REFERENCE, "#555555", dashed=True))
            shown.append(rt["decay_db_per_m"])
        if measured and direction in measured:
            m = measured[direction]
            its.append(_el(hv.Scatter, (m[0], m[1]), ["Frequency (Hz)"], ["Decay rate (dB/m)"],
                           "measured", color="#2ca02c", marker="triangle", size=8,
                           tools=["hover"]))
            shown.append(m[1])
        ylim = _log_lim(shown) or (0.01, 100.0)
        if ylim[0] <= dmin <= ylim[1]:
            x0, x1 = float(min(fr.min(), np.min(fl))), float(max(fr.max(), np.max(fl)))
            its.append(_curve([x0, x1], [dmin, dmin], "Frequency (Hz)", "Decay rate (dB/m)",
                              f"DR_min{VALUE_SEP}{dmin:.3g} dB/m", "#7f7f7f", width=1.5,
                              dash="dotted"))
        x0, x1 = float(min(fr.min(), np.min(fl))), float(max(fr.max(), np.max(fl)))
        panels.append(overlay(its, framewise=True, logx=True, logy=True,
            responsive=True, height=_H, legend_position="right", ylim=ylim,
            yticks=_decade_ticks(*ylim),
            title=f"EN 15461 {direction} decay rate (band mean of accelerance, DR_min "
                  f"{dmin:.3g} dB/m"
                  + ("" if ylim[0] <= dmin <= ylim[1] else ", below the axis") + ")",
            **_log_ticks(x0, x1)))
    return column(panels)  # as drawn live (app.main)


def shapes_plot(s: dict, scale: float = 1.0, phase: float = 0.0, ref: dict | None = None
                ) -> hv.Layout:
    """Rail outline undeformed (grey) and displaced by each wave at phase ``phase`` (rad).

    Plotted with z to the right and y up (the solver's y points down). Each
    wave's displacement is scaled so its largest outline motion is
    ``scale`` x 15 % of the rail height.
    """
    y, z = s["y"], s["z"]
    h = float(np.ptp(y))
    closed = lambda a: np.append(a, a[:1])  # noqa: E731
    panels = []
    for j, lab in enumerate(s["labels"]):
        u = s["u"][j]
        peak = float(np.max(np.abs(u))) or 1.0
        k = scale * 0.15 * h / peak
        d = np.real(u * np.exp(1j * phase))
        items = [_el(hv.Path, [(closed(z), closed(-y))], ["x", "y"], [], color="#bbbbbb",
                     line_width=1, line_join="round")]
        if ref is not None and lab in ref["labels"]:
            jr = ref["labels"].index(lab)
            ur = ref["u"][jr]
            kr = scale * 0.15 * float(np.ptp(ref["y"])) / (float(np.max(np.abs(ur))) or 1.0)
            dr = np.real(ur * np.exp(1j * phase))
            items.append(_el(hv.Path, [(closed(ref["z"] + kr * dr[:, 1]),
                                        closed(-(ref["y"] + kr * dr[:, 0])))], ["x", "y"], [],
                             color="#555555", line_dash="dashed", line_width=1,
                             line_join="round"))
        items.append(_el(hv.Path, [(closed(z + k * d[:, 1]), closed(-(y + k * d[:, 0])))],
                         ["x", "y"], [], color=_c(lab), line_width=2, line_join="round"))
        xi = s["xi"][j]
        panels.append(overlay(items, framewise=True,
            title=f"{lab}: ξ = {xi.real:.3g} {xi.imag:+.3g}i rad/m", width=230, height=250,
            fontsize={"title": "9pt"},
            data_aspect=1, xlabel="z (m)", ylabel="−y (m)", xlim=(-0.12, 0.12),
            ylim=(-0.12, 0.12)))
    return hv.Layout(panels).cols(4).opts(
        title=f"Wave shapes at {s['frequency']:.4g} Hz ({s['caption']})")


def band_steps(f, v):
    """One-third-octave steps: each band's level held across the band, the edges midway
    (geometrically) between neighbouring centres (the outer edges a half band out)."""
    f, v = np.asarray(f, float), np.asarray(v, float)
    if f.size < 2:
        return f, v
    mid = np.sqrt(f[1:] * f[:-1])
    edges = np.concatenate([[f[0] ** 2 / mid[0]], mid, [f[-1] ** 2 / mid[-1]]])
    xs = np.column_stack([edges[:-1], edges[1:]]).ravel()
    ys = np.column_stack([v, v]).ravel()
    return xs, ys


def noise_plot(res, ref=None, a_weighted: bool = True, receiver=(7.5, 1.2)) -> hv.Layout:
    """SPL spectra by component, rail power per wave (railmodel.noise.NoiseResult).

    One-third-octave steps; ``a_weighted`` adds the A-weighting to the spectra (the
    legend always gives the overall dB(A)); ``receiver`` (distance from the track
    centre, height above the rail head, m) names the SPL's reference. Components
    that are absent (zero power, -inf dB: no sleeper on single-layer track) are left out.
    """
    from railmodel.bands import a_weighting_db

    f = np.asarray(res.frequency, float)
    aw = a_weighting_db(f) if a_weighted else 0.0
    unit = "dB(A)" if a_weighted else "dB"
    finite = lambda v: np.where(np.isfinite(v), v, np.nan)  # noqa: E731  (-inf: zero power)
    present = lambda v: bool(np.isfinite(np.asarray(v, dtype=float)).any())  # noqa: E731
    overall = getattr(res, "overall_dba", {}) or {}
    overall_p = getattr(res, "overall_power_dba", {}) or {}

    def label(name, table, key):
        v = table.get(key)
        ok = v is not None and np.isfinite(v)
        return f"{name}{VALUE_SEP}{v:.1f} dB(A)" if ok else name

    d, h = receiver
    ylab = f"SPL ({unit} re 20 µPa at {d:g} m, {h:g} m)"
    plab = f"Sound power ({unit} re 1 pW per wheel)"
    spl = [_curve(*band_steps(f, finite(res.spl_db[c] + aw)), "Frequency (Hz)", ylab,
                  label(c, overall, c), _c(c))
           for c in ("rail", "sleeper", "wheel", "total")
           if c in res.spl_db and present(res.spl_db[c])]
    if ref is not None and present(ref.spl_db["total"]):
        rf = np.asarray(ref.frequency, float)
        raw = a_weighting_db(rf) if a_weighted else 0.0
        spl.append(_curve(*band_steps(rf, finite(ref.spl_db["total"] + raw)),
                          "Frequency (Hz)", ylab,
                          label(REFERENCE, getattr(ref, "overall_dba", {}) or {}, "total"),
                          "#555555", dashed=True))
    spl = spl or [hv.Curve([], "Frequency (Hz)", ylab)]
    waves = [c for c in res.power_db if c.startswith("rail_") and c not in
             ("rail_vertical", "rail_lateral")]
    pw = [_curve(*band_steps(f, finite(res.power_db[c] + aw)), "Frequency (Hz)", plab,
                 label(c[5:], overall_p, c), wave_color(c[5:]))
          for c in waves if present(res.power_db[c])] or [hv.Curve([], "Frequency (Hz)", plab)]
    ticks = _log_ticks(float(f.min()), float(f.max())) if f.size else {}
    return column([
        overlay(spl, framewise=True, logx=True, responsive=True, height=_H,
                             legend_position="right", **ticks,
                             title="Pass-by SPL by component (wheel model: above the plots)"),
        overlay(pw, framewise=True, logx=True, responsive=True, height=_H,
                            legend_position="right", **ticks,
                            title="Rail sound power per wave")])
