"""Server-side PNG/SVG export of Bokeh figures with Debian chromium/chromedriver.

One headless Selenium Chrome driver is created on first use and shared
(behind a lock) by every session of the process. ``RAILMODEL_CHROMIUM`` and
``RAILMODEL_CHROMEDRIVER`` override the binary paths.
"""

from __future__ import annotations

import atexit
import io
import os
import threading
import zipfile

__all__ = ["ExportError", "png_bytes", "svg_text", "zip_bytes", "csv_metadata", "column_units",
           "MOBILITY_VIEW_CSV", "mobility_view_table"]

_LOCK = threading.Lock()
#: seconds the headless browser may take to load Bokeh and draw a view (Bokeh's default,
#: 5 s, is not enough for the five-panel decay view on a loaded machine)
RENDER_TIMEOUT_S = 60
_DRIVER = None
_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync",
          "--disable-dev-shm-usage")


class ExportError(RuntimeError):
    """PNG/SVG export is not possible (no browser/driver on this machine)."""


def _driver():
    global _DRIVER
    if _DRIVER is None:
        try:
            from selenium import webdriver
            from selenium.webdriver.chrome.service import Service
        except ImportError as exc:
            raise ExportError(f"PNG/SVG export needs selenium ({exc})") from None
        binary = os.environ.get("RAILMODEL_CHROMIUM", "/usr/bin/chromium")
        drv = os.environ.get("RAILMODEL_CHROMEDRIVER", "/usr/bin/chromedriver")
        if not (os.path.exists(binary) and os.path.exists(drv)):
            raise ExportError(f"PNG/SVG export needs chromium ({binary}) and chromedriver "
                              f"({drv})")
        opts = webdriver.ChromeOptions()
        opts.binary_location = binary
        for flag in _FLAGS:
            opts.add_argument(flag)
        _DRIVER = webdriver.Chrome(service=Service(drv), options=opts)
        atexit.register(close)
    return _DRIVER


#: width of an exported plot (px): the dashboard's plots stretch to the window, an
#: image has a size of its own
EXPORT_WIDTH = 900


def _figure(obj):
    """The Bokeh figure of ``obj`` without toolbars (an exported image shows the plot),
    plots that stretch in the page given EXPORT_WIDTH."""
    import holoviews as hv
    from bokeh.models import LayoutDOM, Plot

    fig = hv.render(obj, backend="bokeh")
    for m in fig.select({"type": LayoutDOM}):
        if m.sizing_mode not in (None, "fixed"):
            m.sizing_mode = "fixed"
            if isinstance(m, Plot):
                m.width = EXPORT_WIDTH
    if getattr(fig, "sizing_mode", None) not in (None, "fixed"):
        fig.sizing_mode = "fixed"
    for p in fig.select({"type": Plot}):
        p.toolbar_location = None
    if hasattr(fig, "toolbar_location"):
        fig.toolbar_location = None
    return fig


#: seconds BokehJS may take to draw an exported figure in the headless browser (Bokeh's
#: default is 5 s, which a server computing for several sessions on 2 cores overruns)
RENDER_TIMEOUT_S = 60


def png_bytes(obj) -> bytes:
    """PNG of a HoloViews object (rendered with Bokeh in headless chromium)."""
    from bokeh.io.export import get_screenshot_as_png

    fig = _figure(obj)
    with _LOCK:
        img = get_screenshot_as_png(fig, driver=_driver(), timeout=RENDER_TIMEOUT_S)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def svg_text(obj) -> str:
    """SVG of a HoloViews object (all figures switched to the SVG backend)."""
    from bokeh.io.export import get_svg
    from bokeh.models import Plot

    fig = _figure(obj)
    for p in fig.select({"type": Plot}):
        p.output_backend = "svg"
    with _LOCK:
        svgs = get_svg(fig, driver=_driver(), timeout=RENDER_TIMEOUT_S)
    if len(svgs) == 1:
        return svgs[0]
    # several figures (a layout): stack them in one SVG document
    import re

    parts, y, width = [], 0, 0
    for s in svgs:
        w = float(re.search(r'width="([\d.]+)', s).group(1))
        h = float(re.search(r'height="([\d.]+)', s).group(1))
        parts.append(f'<g transform="translate(0,{y})">{s}</g>')
        y += h
        width = max(width, w)
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:g}" height="{y:g}">'
            + "".join(parts) + "</svg>")


#: units of the exported columns by name (the CLI's column names; mobility columns are
#: complex mobility parts, noise columns levels of one component)
_UNITS = {"frequency_hz": "Hz", "wave": "name", "xi_real": "rad/m", "xi_imag": "rad/m",
          "decay_db_per_m": "dB/m", "dr_min_db_per_m": "dB/m", "far_end_db": "dB",
          "valid": "1 valid band, 0 not", "dof": "name", "real": "m/(s N)",
          "imag": "m/(s N)", "direction": "name", "method": "name",
          "limit_db_per_m": "dB/m", "margin_db_per_m": "dB/m", "pass": "1 pass, 0 fail"}
_LEVELS = {"noise_spl.csv": "dB re 20 uPa at the receiver", "noise_power.csv":
           "dB re 1 pW per wheel"}


def column_units(name: str, table) -> dict[str, str]:
    """Unit of each column of the exported table ``name`` (a CSV file name)."""
    out = {}
    for col in table:
        if name in _LEVELS and col != "frequency_hz":
            out[col] = _LEVELS[name]
        elif name == "shapes.csv" and col in ("real", "imag"):
            out[col] = "normalised wave shape (m or rad per DOF)"
        elif col.startswith(("real_", "imag_")) and name.startswith("mobility_"):
            out[col] = "m/(s N) (one wave's part)"
        else:
            out[col] = _UNITS.get(col, "-")
    return out


def csv_metadata(name: str, table, config, preset: str, grid, version: str,
                 units: dict | None = None, view: str = "") -> str:
    """Two comment lines above an exported CSV: railmodel version, preset, frequency grid,
    what the view showed (``view``, e.g. the mobility points and quantity) and the
    configuration in SI (as ``--set``); then the unit of every column (``units``, else
    :func:`column_units`). Readers: ``pandas.read_csv(f, comment="#")``,
    ``numpy.genfromtxt(f, skip_header=2, ...)``."""
    def clean(v):
        return str(v).replace("\n", " ").replace("\r", " ")
    cfg = "; ".join(f"{k}={clean(v)}" for k, v in config.items())
    cols = units if units is not None else column_units(name, table)
    units_text = "; ".join(f"{c} [{clean(u)}]" for c, u in cols.items())
    shown = f"view: {clean(view)}; " if view else ""
    return (f"# railmodel {clean(version) or 'development'}; {name}; preset {clean(preset)}; "
            f"grid {grid[0]:g}-{grid[1]:g} Hz, {grid[2]} points; {shown}"
            f"configuration (SI): {cfg}\n"
            f"# units: {units_text}\n")


#: the Mobility view's curves as drawn: the chosen points in the chosen quantity
MOBILITY_VIEW_CSV = "mobility_view.csv"
#: SI unit of each mobility quantity (complex parts); the dB reference is app.points'
_QUANTITY_UNITS = {"receptance": "m/N", "mobility": "m/(s N)", "accelerance": "m/(s^2 N)"}


def _point_text(section, cfg, spec: str) -> str:
    """A spec with the contact point's place (``y@contact`` at z = 5 mm...)."""
    from . import points

    out = []
    for p in dict.fromkeys(points.parse_spec(spec)):
        if p.endswith("@contact"):
            pt = points.resolve(section, cfg, p)
            out.append(f"{p} at y = {1e3 * pt.y:.4g} mm, z = {1e3 * pt.z:.4g} mm, "
                       "solver axes")
    return spec + (f" ({', '.join(out)})" if out else "")


def mobility_view_table(snap: dict) -> tuple[dict, dict, str]:
    """(table, units, view text) of the Mobility view as a session's snapshot
    (``app.main.Dashboard._snapshot``) draws it: for each chosen point
    (:mod:`app.points`, ``contact`` at ``noise.contact_offset``) the complex quantity
    (real, imag, SI), its level (dB, the view's axis) and phase (deg); per-wave parts and
    the classical Timoshenko model when the view shows them. The same cached stages as
    the view (:func:`app.compute.view_data`), so the numbers are the plotted ones.

    On periodic track the view draws the three thesis mobilities at the load positions
    (mid-span, above a sleeper, the contact position) in mobility: so does the table,
    and the view text says that the chosen points do not apply there."""
    import numpy as np

    from . import compute, compute_extra, points

    key, grid = snap["key"], snap["grid"]
    cfg = dict(key)
    table: dict = {}
    units: dict = {"frequency_hz": "Hz"}

    def put(col, values, unit):
        table[col] = values
        units[col] = unit

    def complex_cols(tag, v, unit, level_ref):
        v = np.asarray(v)
        put(f"real_{tag}", v.real, unit)
        put(f"imag_{tag}", v.imag, unit)
        if level_ref is not None:
            with np.errstate(divide="ignore"):
                put(f"db_{tag}", 20 * np.log10(np.abs(v)), level_ref)
            put(f"phase_deg_{tag}", np.degrees(np.angle(v)), "deg")

    if compute_extra.periodic(key):
        q = "mobility"
        unit, ref = _QUANTITY_UNITS[q], points.QUANTITIES[q][1]
        positions = compute_extra.load_positions(key)
        names = list(compute.MOBILITIES)
        for name in names:
            r = compute_extra.periodic_mobility(key, grid, name)
            table.setdefault("frequency_hz", np.asarray(r["frequency"], float))
            fp, rp = compute.MOBILITIES[name]
            spec = fp if fp == rp else f"{fp}>{rp}"
            for lab, v in r["curves"].items():
                complex_cols(f"{spec}@{lab.replace(' ', '_')}", v, unit, ref)
        where = "; ".join(f"{lab} {x:.4g} m from a sleeper" for lab, x in positions.items())
        view = (f"periodic track: mobility of {', '.join(names)} with the load at {where} "
                "(the chosen points apply on continuous track only)")
        return table, units, view
    q = snap.get("quantity", "mobility")
    specs = points.split(snap.get("points", points.join(points.DEFAULT)))
    unit, ref = _QUANTITY_UNITS[q], points.QUANTITIES[q][1]
    section = compute.track(key).section
    for spec in specs:
        r = compute.mobility(key, grid, spec, "coupled", q)
        table.setdefault("frequency_hz", np.asarray(r["frequency"], float))
        complex_cols(spec, r["total"], unit, ref)
        if snap.get("per_wave"):
            for lab, v in r["per_wave"].items():
                complex_cols(f"{spec}_{lab}", v, f"{unit} (one wave's part)", None)
        if snap.get("classical"):
            c = compute.mobility(key, grid, spec, "timoshenko", q)
            complex_cols(f"{spec}_timoshenko", c["total"], f"{unit} (classical Timoshenko)",
                         ref)
    extras = [w for w, on in (("per-wave parts", snap.get("per_wave")),
                              ("classical Timoshenko", snap.get("classical"))) if on]
    view = (f"mobility view, {q} ({unit}); points (force>response) "
            + ", ".join(_point_text(section, cfg, s) for s in specs)
            + (f"; with {' and '.join(extras)}" if extras else ""))
    return table, units, view


def zip_bytes(files: dict[str, bytes | str]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in files.items():
            zf.writestr(name, data)
    return buf.getvalue()


def close() -> None:
    global _DRIVER
    with _LOCK:
        if _DRIVER is not None:
            _DRIVER.quit()
            _DRIVER = None
