"""The Panel dashboard: generic controls from ``railmodel.config.KEYS`` and five live views.

:class:`Dashboard` is a ``pn.viewable.Viewer`` around one :class:`~app.state.AppState`
per browser session. Controls are built from the key metadata (group, unit,
SI range, log, display unit, choices, applies_to, source), so keys other
modules register appear without changes here. Only the visible tab is
redrawn after a change (the others are marked stale and redrawn when shown);
the compute stages are cached in :mod:`app.compute`.
"""

from __future__ import annotations

import csv
import io
import math
import os
import threading
import time
import weakref
from collections.abc import Mapping
from contextlib import ExitStack, contextmanager
from urllib.parse import urlencode

from functools import partial

import holoviews as hv
import numpy as np
import panel as pn

from bokeh.core.validation import silence
from bokeh.core.validation.warnings import EMPTY_LAYOUT
from panel.io.state import set_curdoc

from railmodel.config import KEYS, PRESETS
from railmodel.errors import InputError
from railmodel.io import table_to_csv

from . import (animation, compute, filecheck, inputs, jobs, overlays, periodic_controls,
               periodic_view, safe, viewtools, views)
from . import collector, gate, layout, shell
from .layout import help_pane
from .state import AppState
from .upload import SizedFileInput

__all__ = ["Dashboard", "create_app", "application", "serve", "MAX_UPLOAD_BYTES", "VIEW_NAMES",
           "live_sessions", "BUSY_AFTER_S"]

#: uploads larger than this are refused (default; RAILMODEL_MAX_FILE_BYTES sets another)
MAX_UPLOAD_BYTES = inputs.DEFAULT_MAX_BYTES
#: a compute still running after this long marks its view busy ("computing...")
BUSY_AFTER_S = 0.3


def _executor():
    """Threads of the server process shared by all sessions (:func:`app.jobs.threads`)."""
    return jobs.threads()


VIEW_NAMES = compute.VIEWS
_GROUP_ORDER = ("rail", "support", "pads", "ballast", "sleeper", "model", "classical", "noise")

pn.extension(notifications=False)
# the tabs' holders are empty until the tab is first shown (Dashboard._unshown): on
# purpose, not a layout mistake for Bokeh's document check to log for every session
silence(EMPTY_LAYOUT, True)
_Tick = hv.streams.Stream.define("Tick", tick=0)

_LOG_FORMAT: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _log_format():
    """The log-slider tick formatter of the current document (a Bokeh model belongs to
    one document only, so sessions must not share it; within one page it is shared)."""
    from bokeh.models import CustomJSTickFormatter

    doc = pn.state.curdoc
    fmt = _LOG_FORMAT.get(doc) if doc is not None else None
    if fmt is None:
        fmt = CustomJSTickFormatter(code="return Number((10**tick).toPrecision(3))"
                                         ".toString()")
        if doc is not None:
            _LOG_FORMAT[doc] = fmt
    return fmt


@contextmanager
def _batched(freeze: bool = False):
    """Changes to the session's Bokeh models inside go out as one websocket message
    (``freeze``: and one document model recompute); no-op without a document."""
    doc = pn.state.curdoc
    with ExitStack() as stack:
        if doc is not None:
            if freeze:
                stack.enter_context(doc.models.freeze())
            stack.enter_context(pn.io.hold(doc))
        yield


#: sidebar controls fill the sidebar's width and their labels wrap (never cut)
_FIT = {"sizing_mode": "stretch_width",
        "stylesheets": [layout.WRAP_CSS]}


def _panel_item(holder: dict, i: int, tick: int = 0):
    """Panel ``i`` of a view's current object (a DynamicMap's callback)."""
    return holder["obj"].values()[i]  # overlays carry framewise=True (views)


def _page_views(pane) -> list:
    """(root reference, Panel's (viewable, root, document, comm)) of each page ``pane`` is
    in, the template's fake root left out (Panel's own rule for updating a pane)."""
    from panel.io.state import state as pstate

    return [(r, pstate._views[r]) for r in list(pane._models)
            if r in pstate._views and r not in pstate._fake_roots]


class _Rendered:
    """A view of a new structure rendered in the drawing thread (``Dashboard._prerender``):
    the object, the holder and stream its panels read, the HoloViews plot, the pane's
    root reference it was rendered for."""

    __slots__ = ("obj", "holder", "stream", "plot", "ref")

    def __init__(self, obj, holder, stream, plot, ref) -> None:
        self.obj, self.holder, self.stream, self.plot, self.ref = obj, holder, stream, plot, ref


class KeySlider(pn.widgets.FloatSlider):
    """A key's slider whose moves reach the session at once: Panel holds a change from
    the browser for 50 ms (``_debounce``) to batch it with others, unless it is one of
    ``_priority_changes``; a key step sends ``value`` and then ``value_throttled``, and
    the wait was 50 ms of every slider step (issue 13: the step's server share)."""

    _priority_changes = ["value", "value_throttled"]


class _Control:
    """One configuration key's widget(s): SI value in, SI value out."""

    def __init__(self, key, value, on_change, on_upload=None):
        self.key, self.on_change = key, on_change
        unit = key.display_unit or ("" if key.unit == "-" else key.unit)
        label = key.doc + (f" ({unit})" if unit else "")
        if key.choices and len(key.doc) > 60:  # a long enumeration: the key, doc in the tooltip
            label = key.name
        # the tooltip names the key, its meaning (every choice of an enumeration: the
        # support type lists all four) and its thesis source
        desc = f"`{key.name}` ({key.unit}): {key.doc}" + (f". Thesis: {key.source}"
                                                          if key.source else "")
        self.scale = key.display_scale
        self.toggle = None
        self.slider = None
        self.entry = None
        css = [f"rm-key-{key.name.replace('.', '-')}"]
        if key.kind == "bool":
            self.widget = pn.widgets.Checkbox(name=label, value=bool(value), css_classes=css,
                                              **_FIT)
            self.widget.param.watch(self._changed, "value")
        elif key.choices:
            opts = list(key.choices)
            if value not in opts:
                opts.append(value)
            self.widget = pn.widgets.Select(name=label, options=opts, value=value,
                                            description=desc, css_classes=css, **_FIT)
            self.widget.param.watch(self._changed, "value")
        elif key.low is not None and key.high is not None:
            lo, hi = key.low * self.scale, key.high * self.scale
            if key.log:
                self.slider = KeySlider(
                    name=label, start=math.log10(lo), end=math.log10(hi),
                    step=(math.log10(hi) - math.log10(lo)) / 400, format=_log_format(),
                    css_classes=css, **_FIT)
            else:
                self.slider = KeySlider(name=label, start=lo, end=hi,
                                                     step=(hi - lo) / 400, css_classes=css,
                                                     **_FIT)
            self.slider.param.watch(self._changed, "value_throttled")
            # the value typed in display units next to the slider (any value railmodel
            # accepts; out of range: the message, and the control goes back)
            self.entry = pn.widgets.FloatInput(
                value=None, width=72, margin=(18, 2, 0, 0),
                css_classes=[f"rm-entry-{key.name.replace('.', '-')}"],
                placeholder=unit or "value")
            self.entry.param.watch(self._typed, "value")
            if key.kind == "float?" or key.name == "curvature_radius":
                text = "straight (infinite radius)" if key.name == "curvature_radius" else \
                    "default: " + (key.doc.split("(none: ")[-1].rstrip(")")
                                   if "(none: " in key.doc else "none")
                self.toggle = pn.widgets.Checkbox(name=text, css_classes=css)
                self.toggle.param.watch(self._changed, "value")
                self.widget = pn.Column(self.toggle, self.slider, margin=0,
                                        sizing_mode="stretch_width")
            else:
                self.widget = self.slider
        elif key.kind in ("str", "str?"):
            self.widget = pn.widgets.TextInput(name=label, description=desc, css_classes=css,
                                               **_FIT)
            self.widget.param.watch(self._changed, "value")
        else:  # a number without a slider range: typed, validated by railmodel
            self.widget = pn.widgets.FloatInput(name=label, description=desc, css_classes=css,
                                                **_FIT)
            self.widget.param.watch(self._changed, "value")
        self.error = pn.pane.HTML("", css_classes=["rm-error"], visible=False,
                                  styles={"color": "#b00020"}, margin=(0, 10))
        self.tooltip = desc
        head = self.widget
        if key.kind == "bool":  # widgets without a description
            head = pn.Row(self.widget, pn.widgets.TooltipIcon(value=desc, margin=(12, 0)),
                          margin=0, sizing_mode="stretch_width")
        elif self.slider is not None:
            slider_row = pn.Row(self.slider, self.entry,
                                pn.widgets.TooltipIcon(value=desc, margin=(12, 0)), margin=0,
                                sizing_mode="stretch_width")
            head = pn.Column(self.toggle, slider_row, margin=0, sizing_mode="stretch_width") \
                if self.toggle is not None else slider_row
        self.upload = None
        if key.name in inputs.file_keys() and on_upload is not None:
            # files come from the browser (or a name in the operator's data folder)
            self.upload = SizedFileInput(
                accept=".csv,.txt,.dxf" if key.name == "rail.outline" else ".csv,.txt",
                max_size=inputs.max_file_bytes(),
                css_classes=[f"rm-upload-{key.name.replace('.', '-')}"],
                on_file=partial(on_upload, key.name),
                on_refused=lambda name, size: on_upload(key.name, name, None, size))
            head = pn.Column(head, pn.pane.HTML(safe.para(
                "upload a file, or type a file name in the server's data folder"),
                margin=(0, 10), styles={"font-size": "85%"}), self.upload, margin=0)
        # the error pane joins the column on the first message: controls that never
        # complain add no models to the page (every model costs on each update)
        self.panel = pn.Column(head, margin=0)
        self.syncing = False
        self.note = None
        self.set(value)

    def _slider_si(self) -> float:
        v = self.slider.value
        v = 10 ** v if self.key.log else v
        return v / self.scale

    def get(self):
        if self.slider is None:
            return self.widget.value
        if self.toggle is not None and self.toggle.value:
            return math.inf if self.key.name == "curvature_radius" else None
        return self._slider_si()

    def set(self, value) -> None:
        self.syncing = True
        try:
            if self.slider is None:
                if self.key.choices and value not in self.widget.options:
                    self.widget.options = [*self.widget.options, value]
                if self.key.kind in ("str", "str?") and not self.key.choices:
                    value = "" if value is None else str(value)
                self.widget.value = value
                return
            special = value is None or (isinstance(value, float) and math.isinf(value))
            if self.toggle is not None:
                self.toggle.value = special
                self.slider.disabled = special
            if special and self.slider.value == self.slider.start:
                # unticking "straight"/"default" starts at a realistic value, not the end
                # of the range (a 4 m radius): 300 m for curvature, else mid-range
                v = 300.0 * self.scale if self.key.name == "curvature_radius" else None
                if v is None:
                    lo, hi = self.key.low * self.scale, self.key.high * self.scale
                    v = math.sqrt(lo * hi) if self.key.log else (lo + hi) / 2
                self.slider.value = math.log10(v) if self.key.log else v
            if not special:
                v = float(value) * self.scale
                if self.key.log:
                    v = math.log10(max(v, 1e-300))
                v = min(max(v, self.slider.start), self.slider.end)
                self.slider.value = v
            self._show_entry()
        finally:
            self.syncing = False

    def _show_entry(self) -> None:
        """The numeric entry shows the slider's value (display units)."""
        if self.entry is None:
            return
        v = self.slider.value
        v = 10 ** v if self.key.log else v
        was, self.syncing = self.syncing, True
        try:
            self.entry.value = viewtools.display_round(v)
            self.entry.disabled = bool(self.toggle is not None and self.toggle.value)
        finally:
            self.syncing = was

    def _changed(self, event) -> None:
        if self.syncing:
            return
        if self.toggle is not None:
            self.slider.disabled = self.toggle.value
        self._show_entry()
        self.on_change(self.key.name, self.get())

    def _typed(self, event) -> None:
        """A number typed in the entry (display units): the slider follows, the value is
        sent in SI (railmodel validates it)."""
        if self.syncing or event.new is None:
            return
        v = float(event.new)
        if not math.isfinite(v) or (self.key.log and v <= 0):
            self.on_change(self.key.name, v / self.scale if math.isfinite(v) else v)
            return
        self.syncing = True
        try:
            s = math.log10(v) if self.key.log else v
            self.slider.value = min(max(s, self.slider.start), self.slider.end)
        finally:
            self.syncing = False
        self.on_change(self.key.name, viewtools.entry_to_si(v, self.scale))

    def show_note(self, text: str) -> None:
        """A plain note under the control ('' removes it)."""
        if getattr(self, "note", None) is None:
            if not text:
                return
            self.note = pn.pane.HTML("", css_classes=["rm-note"], margin=(0, 10),
                                     styles={"font-size": "85%"}, sizing_mode="stretch_width")
            self.panel.append(self.note)
        self.note.object = safe.para(text) if text else ""
        self.note.visible = bool(text)

    def show_error(self, text: str | None) -> None:
        self.error.object = safe.warning(text) if text else ""
        self.error.visible = bool(text)
        if text and self.error not in self.panel.objects:
            self.panel.append(self.error)


class _Controls(Mapping):
    """Every configuration key's :class:`_Control`, built on first use: a session's first
    page builds only the controls its open cards show (a collapsed card's are built when
    it is opened), so it costs less to create and to draw."""

    def __init__(self, build):
        self._build, self._made = build, {}

    def __getitem__(self, name: str) -> _Control:
        ctl = self._made.get(name)
        if ctl is None:
            if name not in KEYS:
                raise KeyError(name)
            ctl = self._made[name] = self._build(name)
        return ctl

    def __contains__(self, name) -> bool:
        return name in KEYS

    def __iter__(self):
        return iter(KEYS)

    def __len__(self) -> int:
        return len(KEYS)

    def built(self) -> list:
        """(name, control) of the controls built so far."""
        return list(self._made.items())


def parse_measured_csv(data: bytes, name: str = "upload") -> dict:
    """Measured decay CSV -> {direction: (frequency, decay)}; InputError if malformed.

    Columns ``frequency_hz`` and ``decay_db_per_m`` (the CLI's tdr columns),
    optionally ``direction`` (vertical/lateral, default vertical); at most
    100000 rows.
    """
    field = "measured decay CSV"
    text = inputs.read_upload(data, name, field)
    rows = list(csv.reader(io.StringIO(text)))
    if len(rows) > 100001:
        raise InputError(field, f"{len(rows) - 1} rows", "at most 100000 rows")
    if not rows or not {"frequency_hz", "decay_db_per_m"} <= set(c.strip() for c in rows[0]):
        raise InputError(field, rows[0] if rows else "empty file",
                         "a header with frequency_hz and decay_db_per_m (optional direction)")
    head = [c.strip() for c in rows[0]]
    fi, di = head.index("frequency_hz"), head.index("decay_db_per_m")
    ri = head.index("direction") if "direction" in head else None
    out: dict = {}
    for n, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        try:
            f, d = float(row[fi]), float(row[di])
        except (ValueError, IndexError):
            raise InputError(f"{field} line {n}", ",".join(row),
                             "numbers in frequency_hz and decay_db_per_m") from None
        if not (math.isfinite(f) and 0 < f <= 1e5 and math.isfinite(d) and 0 < d <= 1e3):
            raise InputError(f"{field} line {n}", ",".join(row),
                             "0 < frequency_hz <= 1e5 and 0 < decay_db_per_m <= 1000")
        direction = row[ri].strip() if ri is not None else "vertical"
        if direction not in ("vertical", "lateral"):
            raise InputError(f"{field} line {n}", direction, "vertical or lateral")
        out.setdefault(direction, ([], []))
        out[direction][0].append(f)
        out[direction][1].append(d)
    if not out:
        raise InputError(field, "no data rows", "at least one row")
    return {k: (np.array(v[0]), np.array(v[1])) for k, v in out.items()}


class Dashboard(pn.viewable.Viewer):
    """One session's dashboard (a Viewer: ``pn.panel(Dashboard())`` or ``.servable()``)."""

    def __init__(self, state: AppState | None = None, **params):
        super().__init__(**params)
        self.state = state or AppState()
        self.measured: dict | None = None
        self.timings: list[float] = []
        self._stale = set(VIEW_NAMES)
        self._current: dict = {}
        self._sigs: dict = {}
        self._streams: dict = {}
        self._holders: dict = {}  # view -> {"obj": its current object} its panels read
        self._syncing = False
        self._doc = pn.state.curdoc
        self._pending: dict | None = None  # the view being computed off the event loop
        self._again = False
        self._lock = threading.RLock()
        self.computing = False
        self._build_controls()
        self._build_views()
        self._build_tools()
        self.state.param.watch(self._on_config, ["config"])
        self.state.param.watch(self._on_settings, ["fmin", "fmax", "n", "classical",
                                                   "per_wave", "reference", "quantity",
                                                   "points"])
        self.state.param.watch(self._on_errors, ["errors"])
        #: the sidebar and the main column (the template of app.layout holds them)
        self.sidebar = pn.Column(*self._sidebar, sizing_mode="stretch_width",
                                 css_classes=["rm-sidebar"])
        self.main = pn.Column(pn.Row(self.busy, self.status, self.axis_lock.widget),
                              self.message, self.tabs, self.overlay_table,
                              sizing_mode="stretch_width")
        # as a plain Viewer (a notebook, pn.panel(Dashboard())): header over the two
        self._layout = pn.Column(
            pn.Row(pn.pane.HTML("<h3>railmodel</h3>", margin=(0, 10)),
                   *layout.header_items(self)),
            pn.Row(pn.Column(self.sidebar, width=340), self.main,
                   sizing_mode="stretch_width"),
            sizing_mode="stretch_width")

    # --- controls -----------------------------------------------------------------
    def _build_controls(self) -> None:
        st = self.state
        self.preset = pn.widgets.Select(name="Preset", options=list(PRESETS), value=st.preset,
                                        description="named tracks (railmodel presets)",
                                        css_classes=["rm-preset"])
        self.preset.param.watch(lambda e: self._load_preset(e.new), "value")
        #: every key's control, built when its card first shows it (or on first access)
        self.controls = _Controls(self._new_control)
        groups: dict[str, list] = {}
        for name, key in KEYS.items():
            groups.setdefault(key.group, []).append(name)
        self._card_keys = groups
        order = sorted(groups, key=lambda g: (_GROUP_ORDER.index(g) if g in _GROUP_ORDER
                                              else len(_GROUP_ORDER), g))
        self.cards = {g: pn.Card(title=g.capitalize(),
                                 collapsed=g not in
                                 ("rail", "support", "pads"), margin=(2, 0),
                                 sizing_mode="stretch_width")
                      for g in order}
        for card in self.cards.values():
            card.param.watch(lambda e: self._update_visibility(), "collapsed")
        self.fmin = pn.widgets.FloatInput(name="f min (Hz)", value=st.fmin, width=95,
                                          css_classes=["rm-fmin"])
        self.fmax = pn.widgets.FloatInput(name="f max (Hz)", value=st.fmax, width=95,
                                          css_classes=["rm-fmax"])
        self.nfreq = pn.widgets.IntInput(name="points", value=st.n, width=80,
                                         css_classes=["rm-n"])
        for w in (self.fmin, self.fmax, self.nfreq):
            w.param.watch(self._set_freq, "value")
        self.freq_error = self._error_pane()
        self.typed = pn.widgets.TextInput(name="Typed setting KEY=VALUE (SI, as --set)",
                                          placeholder="pad.ky=200e6", css_classes=["rm-typed"])
        self.typed.param.watch(lambda e: self.state.set_typed(e.new) if e.new else None,
                               "value")
        self.typed_error = self._error_pane()
        self.classical = pn.widgets.Checkbox(name="Classical Timoshenko overlay (XdB in "
                                             "'Classical')", value=st.classical,
                                             css_classes=["rm-classical"])
        self.classical.param.watch(lambda e: setattr(self.state, "classical", e.new), "value")
        self.per_wave = pn.widgets.Checkbox(name="Per-wave mobility contributions",
                                            value=st.per_wave, css_classes=["rm-perwave"])
        self.per_wave.param.watch(lambda e: setattr(self.state, "per_wave", e.new), "value")
        self._update_visibility()
        self._law_notes()

    def _new_control(self, name: str) -> "_Control":
        """The control of key ``name``, showing the state's value, visibility and error."""
        ctl = _Control(KEYS[name], self.state.config.get(name), self._set_key,
                       self._file_for_key)
        ctl.panel.visible = name in self.state.visible_keys()
        if self.state.errors.get(name):
            ctl.show_error(self.state.errors[name])
        return ctl

    def _error_pane(self):
        return pn.pane.HTML("", css_classes=["rm-error"], visible=False,
                            styles={"color": "#b00020"})

    def _set_key(self, name, value) -> None:
        if self._syncing:
            return
        self.state.set_key(name, value)
        if self.state.errors.get(name):  # rejected: put the control back
            self.controls[name].set(self.state.config.get(name))

    def _file_for_key(self, key: str, name: str, data: bytes | None, size: int = 0) -> None:
        """An upload for a file key: checked, kept in memory, its name set as the value
        (``data`` None: the browser refused a file of ``size`` bytes)."""
        try:
            if data is None:
                raise InputError(key, f"{inputs.safe_name(name)} ({size / 2 ** 20:.1f} MB)",
                                 f"a file of at most {inputs.max_file_bytes() / 2 ** 20:g} MB"
                                 " (refused in the browser, nothing was sent)")
            token = inputs.register_upload(data, name, key)
            # noise-chain files are read only with the noise: read this one now
            filecheck.check(key, data, name)
        except InputError as exc:
            self.state._error(key, exc)
            return
        self._set_key(key, token)

    def _load_preset(self, name) -> None:
        if self._syncing:  # the widget follows a preset loaded from a link or a file
            return
        self.state.load_preset(name)

    def _set_freq(self, _event) -> None:
        if self._syncing:
            return
        self.state.set_frequencies(self.fmin.value, self.fmax.value, self.nfreq.value)

    def _update_visibility(self) -> None:
        # controls that do not apply leave the page (not only hidden): fewer models
        # in the session's document make every update cheaper
        visible = set(self.state.visible_keys())
        for name, ctl in self.controls.built():
            ctl.panel.visible = name in visible
        # a collapsed card's controls join the page (and are built) when it is opened
        for g, card in self.cards.items():
            applicable = [n for n in self._card_keys[g] if n in visible]
            shown = [] if card.collapsed else [self.controls[n].panel for n in applicable]
            if [id(o) for o in card.objects] != [id(o) for o in shown]:
                card.objects = shown
            card.visible = bool(applicable)

    def _sync_controls(self) -> None:
        """Widgets follow the state; their watchers do not feed back while they do
        (a preset from a link must not be re-applied over the link's values)."""
        self._syncing = True
        try:
            for name, ctl in self.controls.built():
                if name in self.state.config and ctl.get() != self.state.config[name]:
                    ctl.set(self.state.config[name])
            if self.preset.value != self.state.preset:
                self.preset.value = self.state.preset
            for w, v in ((self.fmin, self.state.fmin), (self.fmax, self.state.fmax),
                         (self.nfreq, self.state.n), (self.classical, self.state.classical),
                         (self.per_wave, self.state.per_wave)):
                if w.value != v:
                    w.value = v
        finally:
            self._syncing = False

    def _on_errors(self, *_events) -> None:
        errs = self.state.errors
        for name, ctl in self.controls.built():
            ctl.show_error(errs.get(name))
        for pane, fields in ((self.freq_error, ("frequency",)), (self.typed_error, ("typed",)),
                             (self.load_error, ("load", "preset")),
                             (self.upload_error, ("measured",))):
            text = " ".join(errs[f] for f in fields if errs.get(f))
            pane.object = safe.warning(text) if text else ""
            pane.visible = bool(text)
        # messages that belong to no control (a bad URL value, an unknown key) near the plots
        shown = set(self.controls) | {"frequency", "typed", "load", "preset", "measured"}
        other = [errs[f] for f in errs if f not in shown]
        self.message.object = "".join(safe.warning(t) for t in other)
        self.message.visible = bool(other)

    # --- views --------------------------------------------------------------------
    def _build_views(self) -> None:
        # the plots stretch to the window's width (the wave shapes keep their aspect)
        self.panes = {n: pn.pane.HoloViews(None, sizing_mode=_pane_sizing(n), linked_axes=False,
                                           css_classes=[f"rm-view-{n.split()[-1].lower()}"])
                      for n in VIEW_NAMES}
        # each tab holds a holder column: the pane is put back into it whenever the tab
        # is shown again (a tab's models leave the page while it is hidden)
        self.holders = {n: pn.Column(self.panes[n], margin=0,
                                     sizing_mode="stretch_width" if _pane_sizing(n) !=
                                     "fixed" else None)
                        for n in VIEW_NAMES}
        self.shape_freq = pn.widgets.FloatSlider(
            name="Wave-shape frequency (Hz)", start=1.0, end=math.log10(20000.0),
            value=math.log10(self.state.shape_frequency), step=0.005, format=_log_format(),
            css_classes=["rm-shape-frequency"])
        self.shape_freq.param.watch(self._set_shape, "value_throttled")
        self.shape_scale = pn.widgets.FloatSlider(name="Displacement scale", start=0.1, end=5,
                                                  value=self.state.shape_scale, step=0.1)
        self.shape_scale.param.watch(self._set_shape, "value_throttled")
        # a still phase drawn by the server; Play animates in the browser (app.animation)
        self.phase = pn.widgets.IntSlider(name="Phase (deg)", start=0, end=345, step=15,
                                          value=0, width=250, css_classes=["rm-phase"])
        # the user's release of the slider (Panel 1.11 also sets value_throttled when the
        # value is set from Python: _animation_stopped draws that phase itself)
        self._phase_syncing = False
        self.phase.param.watch(lambda e: self._phase_syncing or self._refresh("Wave shapes"),
                               "value_throttled")
        self.animator = animation.ShapeAnimator(frames_for=self._shape_frames,
                                                on_stop=self._animation_stopped,
                                                css_classes=["rm-animator"], width=200,
                                                margin=(18, 10, 0, 10))
        self.mobility_tools = viewtools.MobilityChooser(self.state)
        self.overlays = overlays.Overlays()
        self.overlay_tools = viewtools.OverlayControls(self.overlays, self.state)
        self.overlays.param.watch(lambda e: self._changed(), "items")
        self.overlay_table = pn.pane.HTML("", css_classes=["rm-overlay-table"])
        self.axis_lock = viewtools.AxisLock()
        self.noise_info = pn.pane.HTML("", css_classes=["rm-noise-info"])
        self.noise_aweight = pn.widgets.Checkbox(
            name="A-weighted spectra (the legend gives overall dB(A) either way)",
            value=True, css_classes=["rm-noise-aweight"])
        self.noise_aweight.param.watch(lambda e: (self._stale.add("Noise"),
                                                  self._refresh("Noise")), "value")
        self.cuton_info = pn.pane.HTML("", css_classes=["rm-cuton-info"],
                                       stylesheets=[layout.TABLE_CSS])
        self.noise_table = pn.pane.HTML("", css_classes=["rm-noise-table"],
                                        stylesheets=[layout.TABLE_CSS])
        self.shape_info = pn.pane.HTML("", css_classes=["rm-shape-info"])
        # issue 9/12 controls (app.periodic_controls); the CNOSSOS buttons join in _build_tools
        self.load_position = periodic_controls.LoadPosition(self.state)
        self.noise_tools = pn.Column(margin=0)
        contents = {
            "Dispersion": pn.Column(self.cuton_info, self.holders["Dispersion"],
                                    sizing_mode="stretch_width"),
            "Mobility": pn.Column(self.load_position.panel, self.mobility_tools.panel,
                                  self.holders["Mobility"], sizing_mode="stretch_width"),
            "Decay": self.holders["Decay"],
            "Wave shapes": pn.Column(pn.Row(self.shape_freq, self.shape_scale),
                                     pn.Row(self.animator, self.phase),
                                     self.shape_info, self.holders["Wave shapes"]),
            "Noise": pn.Column(self.noise_info, self.noise_aweight,
                               pn.Card(self.noise_table, title="Overall dB(A) of every "
                                       "component (table)", collapsed=True, margin=(2, 5)),
                               self.noise_tools, self.holders["Noise"],
                               sizing_mode="stretch_width")}
        from .tools import TOOLS  # tool tabs after the views: each a Viewer of the state

        self.tools = {}
        for title, tool in TOOLS:
            self.tools[title] = tool(self.state)
            contents[title] = self.tools[title]
        contents["Help"] = help_pane
        # a tab's content joins the page when the tab is first shown (the first page
        # carries only the first view's: fewer models to build, send and draw); a tab
        # shown again keeps it (Tabs(dynamic=False))
        first = VIEW_NAMES[0]
        self._unshown: dict = {}
        tabs = []
        for title, content in contents.items():
            if title == first:
                tabs.append((title, content))
                continue
            holder = pn.Column(sizing_mode="stretch_width", margin=0)
            self._unshown[title] = (holder, content if content is help_pane else
                                    partial(lambda c: c, content))
            tabs.append((title, holder))
        self.tabs = pn.Tabs(*tabs, dynamic=False, css_classes=["rm-tabs"],
                            sizing_mode="stretch_width")
        self.tabs.param.watch(self._tab_changed, "active")
        self.status = pn.pane.HTML(safe.para("Computing the thesis-soft track…"),
                                   css_classes=["rm-status"])
        # always on the page (a change of `visible` lays the whole page out again)
        # no label: a LoadingSpinner shows its name at all times, so "computing" stood
        # beside "updated" when nothing computed; the status line says what computes
        self.busy = pn.indicators.LoadingSpinner(value=False, size=22, css_classes=["rm-busy"])
        self.message = pn.pane.HTML("", css_classes=["rm-message", "rm-error"], visible=False,
                                    styles={"color": "#b00020"})

    def _shape_frames(self) -> dict:
        """The animation data of the drawn wave shapes (cached compute stages)."""
        st = self.state
        f = round(st.shape_frequency, 6)
        sets = overlays.shape_sets  # Bloch waves on periodic supports, as the view draws
        ref = None if st.reference is None else sets(
            tuple(sorted(st.reference["config"].items())), f)
        named = [(name, sets(key, f)) for name, _, key in self.overlays.snapshot()]
        return animation.shape_frames(sets(st.key, f), st.shape_scale, ref, named)

    def _animation_stopped(self, phase_deg: float) -> None:
        """The browser stopped the animation: the server draws the phase it stopped at."""
        step = self.phase.step
        v = int(round(phase_deg / step) * step) % (self.phase.end + step)
        if v != self.phase.value:
            self._phase_syncing = True
            try:
                self.phase.value = v
            finally:
                self._phase_syncing = False
            self._refresh("Wave shapes")

    def _tab_changed(self, _event) -> None:
        if self.animator.playing and self.active_view != "Wave shapes":
            self.animator.playing = False
        # every tab stays on the page (Tabs(dynamic=False)): a tab shown again keeps its
        # drawn figures and gets new data in place if it went stale while hidden
        name = self.active_view
        if name in self._unshown:  # first shown: its content joins the page
            holder, content = self._unshown.pop(name)
            holder.objects = [content()]
        if name in VIEW_NAMES and name not in self._stale and self._pending is None:
            c = self.state.config
            self.status.object = safe.para(
                f"{c.get('rail.profile')} rail, support {c.get('support.type')}, preset "
                f"{self.state.preset}; {name} shown (up to date)")
        self._refresh()

    def _renew_pane(self, name: str) -> None:
        old = self.panes[name]
        pane = pn.pane.HoloViews(None, sizing_mode=_pane_sizing(name), linked_axes=False,
                                 css_classes=old.css_classes)
        self.panes[name] = pane
        self._sigs.pop(name, None)
        self.holders[name].objects = [pane]

    def _set_shape(self, _event) -> None:
        self.state.param.update(shape_frequency=float(10 ** self.shape_freq.value),
                                shape_scale=float(self.shape_scale.value))
        self._stale.add("Wave shapes")
        self._refresh()

    def _on_config(self, *_events) -> None:
        self._update_visibility()
        self._sync_controls()
        self.diff_table.object = self._diff_html()
        self._curvature_note()
        self._law_notes()
        self._changed()

    #: (key, law key, its value without effect, the note)
    _LAW_NOTES = (
        ("pad.temperature", "pad.frequency_law", "constant",
         "no effect on a constant pad: a pad.frequency_law (zener or a table) is the master "
         "curve the temperature shifts"),
        ("pad.preload", "pad.preload_law", "none",
         "no effect with pad.preload_law = none (pad.ky is the stiffness at any preload)"))

    def _law_notes(self) -> None:
        """Under the pad temperature and preload: when their law makes them inert."""
        built = dict(self.controls.built())
        for name, law, inert, text in self._LAW_NOTES:
            if name in built:
                built[name].show_note(text if self.state.config.get(law) == inert else "")

    def _curvature_note(self) -> None:
        """Under the curvature control: whether the radius has a visible effect (the
        largest shift of a cut-on frequency against the straight track)."""
        ctl = self.controls.get("curvature_radius")
        if ctl is None:
            return
        r = self.state.config.get("curvature_radius")
        text = ""
        if r is not None and math.isfinite(float(r)):
            try:
                shift, wave = compute.curvature_effect(self.state.key)
            except Exception:  # an invalid track: its own message says why
                shift, wave = None, ""
            if shift is not None and shift < compute.VISIBLE_CUTON_SHIFT:
                text = (f"R = {float(r):g} m: curvature moves no cut-on frequency by more "
                        f"than {100 * compute.VISIBLE_CUTON_SHIFT:g} % (largest {wave or '-'} "
                        f"{100 * shift:.2g} %): no visible effect on these plots (thesis "
                        "Section 3.4.5: curvature matters at radii of a few metres)")
            elif shift is not None:
                text = (f"R = {float(r):g} m moves the {wave} cut-on by {100 * shift:.2g} % "
                        "against straight track")
        ctl.show_note(text)

    def _on_settings(self, *_events) -> None:
        self._sync_controls()
        self.diff_table.object = self._diff_html()
        self._changed()

    def _changed(self) -> None:
        self._stale = set(VIEW_NAMES)
        self._push_url()
        self._refresh()

    @property
    def active_view(self) -> str:
        """The name of the tab shown (a view of VIEW_NAMES, a tool tab's title or "Help")."""
        return self.tabs._names[self.tabs.active]

    def show_help(self, *_event) -> None:
        """Show the Help tab (the header's Help link)."""
        self.tabs.active = self.tabs._names.index("Help")

    def _grid(self, settings=None) -> tuple:
        s = settings or self.state.settings()
        return (float(s["fmin"]), float(s["fmax"]), int(s["n"]))

    def _snapshot(self, phase: float | None = None) -> dict:
        """Everything a view is computed from (taken on the event loop; the compute
        thread reads nothing else of the session)."""
        st = self.state
        ref = st.reference
        return {"key": st.key, "grid": self._grid(), "classical": st.classical,
                "per_wave": st.per_wave, "shape_frequency": st.shape_frequency,
                "quantity": st.quantity, "points": st.points,
                "overlays": self.overlays.snapshot(), "config": dict(st.config),
                "shape_scale": st.shape_scale, "measured": self.measured,
                "rkey": None if ref is None else tuple(sorted(ref["config"].items())),
                "phase": float(self.phase.value if phase is None else phase),
                "a_weighted": bool(self.noise_aweight.value)}

    @staticmethod
    def _build(name: str, snap: dict):
        """(HoloViews object, {text pane: html}) of one view, computed here."""
        return Dashboard._view(name, snap, compute.view_data(name, snap))

    @staticmethod
    def _view(name: str, snap: dict, data: dict):
        """One view from its compute results with the named overlays drawn over it and
        their difference table (:mod:`app.overlays`)."""
        hit = periodic_view.build(name, snap)  # periodic track: Bloch-wave views
        if hit is not None:
            obj, texts = hit
        else:  # ISO 3095 margins, wheel modes and share (app.periodic_view)
            obj, texts = periodic_view.extend(name, snap,
                                              *Dashboard._view_plain(name, snap, data), data)
        obj = overlays.extend(name, obj, snap)
        texts["overlay_table"] = overlays.table_html(snap["config"], snap["overlays"])
        return obj, texts

    @staticmethod
    def _view_plain(name: str, snap: dict, data: dict):
        """(HoloViews object, {text pane: html}) of one view from its compute results
        (:func:`app.compute.view_data`): drawing only, no physics, no widgets."""
        texts: dict = {}
        if name == "Dispersion":
            texts["cuton_info"] = _cuton_html(data["cuton"], snap["grid"])
            return views.dispersion_plot(data["waves"], data["cuton"], data["ref"]), texts
        if name == "Mobility":
            return views.mobility_plot(data["res"], data["ref"], data["classical"],
                                       snap["per_wave"], snap.get("quantity", "mobility")), texts
        if name == "Decay":
            return views.decay_plot(data["waves"], data["tdr"], data["limits"], data["ref"],
                                    snap["measured"]), texts
        if name == "Wave shapes":
            s = data["shapes"]
            texts["shape_info"] = safe.para(f"Wave shapes at {s['frequency']:.4g} Hz; "
                                            f"{s['caption']}")
            return views.shapes_plot(s, snap["shape_scale"], np.radians(snap["phase"]),
                                     data["ref"]), texts
        if name == "Noise":
            if not data["available"]:
                texts["noise_info"] = safe.para(
                    "The rolling-noise model is not available in this build "
                    f"(railmodel.noise could not be imported: {data['error']}). "
                    "No noise results are shown.")
                return None, texts
            res = data["res"]
            texts["noise_info"] = safe.para(f"Wheel model: {res.wheel_model}")
            texts["noise_table"] = safe.table(
                ["component", "overall dB(A)"],
                [(c, f"{v:.1f}") for c, v in res.overall_dba.items()
                 if math.isfinite(v)])  # absent components (-inf) left out
            cfg = dict(snap["key"])
            receiver = (float(cfg.get("noise.receiver_distance", 7.5)),
                        float(cfg.get("noise.receiver_height", 1.2)))
            return views.noise_plot(res, data["ref"], snap.get("a_weighted", True),
                                    receiver), texts
        raise KeyError(name)

    def _apply_texts(self, texts: dict) -> None:
        for attr, html in texts.items():
            getattr(self, attr).object = html

    def view_object(self, name: str, phase: float | None = None):
        """The HoloViews object of one view for the current state."""
        obj, texts = self._build(name, self._snapshot(phase))
        self._apply_texts(texts)
        return obj

    def _refresh(self, only: str | None = None) -> None:
        name = self.active_view
        if name not in VIEW_NAMES:  # Help: nothing to compute
            return
        if only is not None and only != name:
            return
        if only is None and name not in self._stale:
            return
        doc = pn.state.curdoc or self._doc
        if doc is None or doc.session_context is None:  # headless: compute here
            t0 = time.perf_counter()
            try:
                obj, texts = self._build(name, self._snapshot())
            except Exception as exc:  # a failing stage must not end the session
                self._failed(name, exc)
                return
            self._finish(name, obj, texts, t0)
            return
        with self._lock:
            if self._pending is not None:  # one compute per session; the last change wins
                self._again = True
                return
            snap = self._snapshot()
            job = {"name": name, "t0": time.perf_counter(), "doc": doc}
            self._pending = job
        # the solver in a compute process (no GIL shared with the server), drawn in a thread
        fut = jobs.view(name, snap, self._draw)
        job["fut"] = fut
        doc.add_timeout_callback(partial(self._mark_busy, job), int(1000 * BUSY_AFTER_S))
        fut.add_done_callback(lambda f: doc.add_next_tick_callback(
            partial(gate.DRAWS.run, self._done, job, f)))  # one view drawn at a time

    def _mark_busy(self, job: dict) -> None:
        if self._pending is not job:
            return
        self.computing = True
        # spinner and status only: a pane's `loading` flag (and a change of `visible`)
        # makes the browser lay the figures out again (a 0.4 s step became 4-6 s)
        self.busy.value = True
        self.status.object = safe.para(f"computing {job['name']}… (the plot shows the "
                                       "previous state until it is done)")

    def _done(self, job: dict, fut) -> None:
        with self._lock:  # the page's build may have drawn it already (start(wait_s))
            if job.get("claimed"):
                return
            job["claimed"] = True
        with set_curdoc(job["doc"]):
            with self._lock:
                self._pending = None
                again, self._again = self._again, False
            self.computing = False
            self.busy.value = False
            name = job["name"]
            exc = fut.exception()
            if exc is not None:
                self._failed(name, exc)
            elif name == self.active_view and not again:
                obj, texts, plan = fut.result()
                self._finish(name, obj, texts, job["t0"], plan)
            if again or self.active_view in self._stale:
                self._refresh()
            elif exc is None and name != self.active_view:
                # the tab changed during the compute to a view drawn before: its status,
                # not the "computing ..." of the view left behind
                self._status_up_to_date(self.active_view)

    def _status_up_to_date(self, name: str) -> None:
        c = self.state.config
        self.status.object = safe.para(
            f"{c.get('rail.profile')} rail, support {c.get('support.type')}, preset "
            f"{self.state.preset}; {name} shown (up to date)")

    def _failed(self, name: str, exc: Exception) -> None:
        if isinstance(exc, InputError):
            self.status.object = safe.warning(f"{exc} (last good results kept)")
        else:
            self.status.object = safe.warning(f"{name} could not be computed: {exc} "
                                              "(last good results kept)")

    def _finish(self, name: str, obj, texts: dict, t0: float, plan=None) -> None:
        self._apply_texts(texts)
        with self.axis_lock.kept(self.panes[name]):  # "Lock axes": ranges kept
            shown = self._show(name, obj, plan, t0)
        self._stale.discard(name)
        if shown:
            self._shown(name, t0)

    def _shown(self, name: str, t0: float) -> None:
        """A view's figures are in the page: animation sources, timing and status."""
        if name == "Wave shapes":  # the browser animates these sources
            animation.tag_sources(self.panes[name])
            self.animator.shapes_changed()
        dt = time.perf_counter() - t0
        self.timings.append(dt)
        c = self.state.config
        self.status.object = safe.para(
            f"{c.get('rail.profile')} rail, support {c.get('support.type')}, "
            f"preset {self.state.preset}; {name} updated in {1e3 * dt:.0f} ms")

    @staticmethod
    def _signature(obj) -> tuple:
        """Structure of a view (panels, element types, labels and dimensions): equal ->
        update in place. The dimensions: another quantity of the mobility view (another
        axis, dB re 1 m/N instead of m/(s N)) is drawn anew (in place it kept the previous
        quantity's range, the curves off the axis)."""
        if obj is None:
            return ()
        return tuple(tuple((type(el).__name__, views.base_label(el.label),
                            tuple(d.name for d in el.dimensions())) for el in
                           (p.values() if isinstance(p, hv.Overlay) else [p]))
                     for p in obj.values())

    def _draw(self, name: str, snap: dict, data: dict):
        """In the drawing thread (:func:`app.jobs.draws`): the view (:meth:`_view`) and,
        when its structure is the drawn one, the plan of its in-place update
        (:meth:`_fast_plan`), so the event loop only applies it."""
        obj, texts = self._view(name, snap, data)
        plan = None
        if self._drawn_alike(name, obj):
            plan = self._fast_plan(name, obj)
        elif obj is not None:
            plan = self._prerender(name, obj)
        return obj, texts, plan

    def _layout_of(self, name: str, obj, holder: dict) -> tuple:
        """(HoloViews layout of one DynamicMap per panel of ``obj``, their stream): the
        panels read ``holder["obj"]``, which :meth:`_show` keeps the view's current
        object (a stream event redraws them from it)."""
        stream = _Tick()
        cols = 4 if name == "Wave shapes" else 1
        # no .opts on the DynamicMaps: they would be re-applied to every frame
        dmaps = [hv.DynamicMap(partial(_panel_item, holder, i), streams=[stream])
                 for i in range(len(obj))]
        return hv.Layout(dmaps).cols(cols).opts(shared_axes=False), stream

    def _prerender(self, name: str, obj):
        """In the drawing thread: a view of a new structure rendered to its Bokeh figures
        for the page's pane (:class:`_Rendered`), so the loop only puts them in the page
        (Panel renders a HoloViews pane's new object on the loop: 0.5-0.7 s for a first
        Dispersion view here, every other session waiting). None: not in a page
        (the pane is rendered when the page is), or in a notebook."""
        pane = self.panes[name]
        views = _page_views(pane)
        if len(views) != 1:
            return None
        ref, (_, root, doc, comm) = views[0]
        if comm is not None or doc is None:  # a notebook's pane: Panel's way
            return None
        holder = {"obj": obj}
        layout, stream = self._layout_of(name, obj, holder)
        # a pane like the page's one renders it as Panel would (theme, margin, mode)
        twin = pn.pane.HoloViews(layout, margin=pane.margin, theme=pane.theme)
        twin._design = pane._design  # the template's design, as the page gave the pane
        return _Rendered(obj, holder, stream, twin._render(doc, None, root), ref)

    def _drawn_alike(self, name: str, obj, sig: tuple | None = None) -> bool:
        """``obj`` has the structure of the drawn view (``sig``: its signature, if known)."""
        if sig is None:
            sig = self._signature(obj)
        return (obj is not None and sig == self._sigs.get(name)
                and self.panes[name].object is not None)

    def _show(self, name: str, obj, plan=None, t0: float | None = None,
              later: bool = True) -> bool:
        """Draw a view: new data go into the existing Bokeh figures when the structure
        is unchanged (one DynamicMap per panel, driven by a stream), else rebuild;
        ``plan``: the in-place update planned in the drawing thread, if any. A new
        structure without figures rendered for it, in a served page, is rendered in the
        drawing thread and put in the page when done (``later``; False returned: not
        drawn yet, :meth:`_adopt` finishes it)."""
        sig = self._signature(obj)
        self._current[name] = obj
        rendered = plan if isinstance(plan, _Rendered) else None
        if self._drawn_alike(name, obj, sig):
            if rendered is not None:  # drawn meanwhile in this structure: in place
                rendered.plot.cleanup()
                plan = None
            self._holders[name]["obj"] = obj
            if not self._fast_update(name, obj, plan):
                with _batched(freeze=True):  # all panels of the view at once
                    self._streams[name].event(tick=self._streams[name].tick + 1)
            return True
        if obj is None:
            self._sigs[name] = sig
            self.panes[name].object = None
            return True
        if rendered is not None and rendered.obj is obj and \
                rendered.ref in self.panes[name]._models:
            # figures rendered in the drawing thread for this page: only put in it
            self._sigs[name] = sig
            self._holders[name], self._streams[name] = rendered.holder, rendered.stream
            self.panes[name].object = rendered.plot
            return True
        if rendered is not None:
            rendered.plot.cleanup()
        if later and self._render_later(name, obj, t0):
            return False
        self._sigs[name] = sig
        holder = self._holders[name] = {"obj": obj}
        layout, self._streams[name] = self._layout_of(name, obj, holder)
        self.panes[name].object = layout
        return True

    def _render_later(self, name: str, obj, t0: float | None) -> bool:
        """A new structure for a served page whose pane was not in the page when the
        drawing thread drew the view (its page still being built, a tab just opened):
        rendered there now, put in the page by :meth:`_adopt`. False: not a served page
        (drawn here, at once)."""
        docs = [view[2] for _, view in _page_views(self.panes[name])]
        if len(docs) != 1 or docs[0] is None or docs[0].session_context is None:
            return False
        doc = docs[0]
        fut = jobs.draws().submit(self._prerender, name, obj)
        t0 = time.perf_counter() if t0 is None else t0
        fut.add_done_callback(lambda f: doc.add_next_tick_callback(
            partial(gate.DRAWS.run, self._adopt, name, obj, t0, doc, f)))
        return True

    def _adopt(self, name: str, obj, t0: float, doc, fut) -> None:
        """On the loop: the figures :meth:`_render_later` had rendered go into the page,
        unless a newer view came meanwhile (or rendering failed: drawn here then)."""
        rendered = None if fut.exception() is not None else fut.result()
        with set_curdoc(doc):
            if self._current.get(name) is not obj:  # superseded
                if rendered is not None:
                    rendered.plot.cleanup()
                return
            with self.axis_lock.kept(self.panes[name]):
                self._show(name, obj, rendered, t0, later=False)
            self._shown(name, t0)

    def _fast_update(self, name: str, obj, plan=None) -> bool:
        """New data straight into the drawn Bokeh sources, ranges, titles and markers
        (``plan``: :meth:`_fast_plan` of ``obj``, made in the drawing thread; used if the
        figures it was made for are still the drawn ones, else planned here). False:
        not possible, the caller redraws through HoloViews."""
        pane = self.panes[name]
        drawn = self._drawn_plots(pane)
        if plan is None or len(plan[0]) != len(drawn) or any(
                a is not b for a, b in zip(plan[0], drawn)):
            plan = self._fast_plan(name, obj)
        if plan[1] is None:
            return False
        with _batched():
            for todo in plan[1]:
                for model, attr, value in todo:
                    setattr(model, attr, value)
        return True

    @staticmethod
    def _drawn_plots(pane) -> tuple:
        """A pane's drawn HoloViews plots (a plan is made for them). Panel's template
        aliases the plots of a pane drawn with the page under its fake root (the root of
        its pre-processing, never shown): that alias is the same plot, not another one
        (a first view drawn into the page counted twice and every step redrew it)."""
        from panel.io.state import state as pstate

        return tuple(p[0] for ref, p in list(pane._plots.items())
                     if ref not in pstate._fake_roots)

    def _fast_plan(self, name: str, obj):
        """(drawn plots, model updates that put ``obj``'s data into them, or None if that
        is not possible). Reads the figures only (so it can run in the drawing thread).

        Same structure as drawn (checked by the caller's signature): each element's
        data come from its HoloViews plot's own ``get_data`` (so columns, hover
        fields and log handling are HoloViews'), the axis ranges follow the data
        with HoloViews' default padding (framewise), explicit limits are kept.
        No new Bokeh models, so no document recompute: this is what keeps a slider
        step fast. Anything unexpected gives no updates and the caller redraws through
        HoloViews (the DynamicMap stream).
        """
        from bokeh.core.properties import value
        from bokeh.models import Legend
        from holoviews.core.util import range_pad
        from holoviews.plotting.bokeh.element import OverlayPlot

        pane = self.panes[name]
        drawn = self._drawn_plots(pane)
        try:
            if len(drawn) != 1:
                return drawn, None
            overlays = drawn[0].traverse(lambda p: p, [OverlayPlot])
            panels = list(obj.values())
            if len(overlays) != len(panels):
                return drawn, None
            updates = []
            for op, ov in zip(overlays, panels):
                items = list(ov.values()) if isinstance(ov, hv.Overlay) else [ov]
                subs = list(op.subplots.values())
                if len(subs) != len(items):
                    return drawn, None
                opts = hv.Store.lookup_options("bokeh", ov, "plot").kwargs
                xs, ys, todo = [], [], []
                for sp, el in zip(subs, items):
                    if isinstance(el, (hv.VLine, hv.HLine)):
                        glyph = sp.handles.get("glyph")
                        if glyph is None or not hasattr(glyph, "location"):
                            return drawn, None
                        todo.append((glyph, "location", float(el.data)))
                        (xs if isinstance(el, hv.VLine) else ys).append(float(el.data))
                        continue
                    src = sp.handles.get("source")
                    if src is None:
                        return drawn, None
                    data = sp.get_data(el, {}, {})[0]
                    if set(data) != set(src.data):
                        return drawn, None
                    todo.append((src, "data", data))
                    if isinstance(el, hv.Path):
                        xs.extend(np.concatenate(data["xs"]) if data["xs"] else [])
                        ys.extend(np.concatenate(data["ys"]) if data["ys"] else [])
                    elif len(el):
                        xs.extend(el.dimension_values(0))
                        ys.extend(el.dimension_values(1))
                # HoloViews' own padding of the first element's plot, e.g. (0, 0.1) for
                # curves: none along x, 10 % of the span along y
                pad = subs[0].padding
                pads = tuple(pad) if isinstance(pad, tuple) else (pad, pad)
                plot = op.handles["plot"]
                # legend labels carry values ("rail: 85.3 dB(A)", "DR_min: 0.11 dB/m")
                renderers = {id(sp.handles.get("glyph_renderer")): el.label
                             for sp, el in zip(subs, items) if el.label}
                # the legends sit in the plot's panels (plot.select walked every model of
                # the figure: more than half of a slider step's update)
                legends = [m for m in (*plot.center, *plot.above, *plot.below, *plot.left,
                                       *plot.right) if isinstance(m, Legend)]
                for leg in legends:
                    for it in leg.items:
                        new = next((renderers[id(r)] for r in it.renderers
                                    if id(r) in renderers), None)
                        if new is not None and getattr(it.label, "value", None) != new:
                            todo.append((it, "label", value(new)))
                for ax, tk in (("xaxis", opts.get("xticks")), ("yaxis", opts.get("yticks"))):
                    axes = getattr(plot, ax, None)
                    if isinstance(tk, list) and axes and hasattr(axes[0].ticker, "ticks"):
                        todo.append((axes[0].ticker, "ticks", [float(t[0]) for t in tk]))
                        todo.append((axes[0], "major_label_overrides",
                                     {float(t[0]): str(t[1]) for t in tk}))
                title = opts.get("title")
                if isinstance(title, str) and plot.title is not None:
                    todo.append((plot.title, "text", title))
                for axis, vals, lim, log, p in (("x_range", xs, opts.get("xlim"),
                                                 opts.get("logx", False), pads[0]),
                                                ("y_range", ys, opts.get("ylim"),
                                                 opts.get("logy", False), pads[1])):
                    rng = op.handles.get(axis)
                    if lim is not None:  # explicit limits of the new view (framewise)
                        if rng is None:
                            return drawn, None
                        todo.append((rng, "start", float(lim[0])))
                        todo.append((rng, "end", float(lim[1])))
                        continue
                    v = np.asarray(vals, dtype=float)
                    v = v[np.isfinite(v) & ((v > 0) if log else True)]
                    if v.size == 0:
                        continue
                    lo, hi = float(v.min()), float(v.max())
                    if hi <= lo:
                        continue
                    lo, hi = range_pad(lo, hi, p, log)
                    rng = op.handles.get(axis)
                    if rng is None:
                        return drawn, None
                    todo.append((rng, "start", float(lo)))
                    todo.append((rng, "end", float(hi)))
                updates.append(todo)
        except Exception:
            return drawn, None
        return drawn, updates


    # --- compare, export, state -----------------------------------------------------
    def _diff_html(self) -> str:
        if self.state.reference is None:
            return safe.para("No reference pinned.")
        d = self.state.differences()
        if not d:
            return safe.para("Reference pinned (dashed); no parameter differs yet.")
        return safe.table(["key", "reference", "current"],
                          [(k, overlays.display(k, a), overlays.display(k, b)) for k, a, b in d])

    def export_table_names(self) -> list[str]:
        from . import export

        names = ["cuton.csv", "dispersion.csv", "wavedecay.csv", "tdr_vertical.csv",
                 "tdr_lateral.csv", "iso3095_margins.csv", "shapes.csv"]
        names += [export.MOBILITY_VIEW_CSV]  # the Mobility view's chosen points
        names += [f"mobility_{m.split(' (')[0].replace(' ', '_')}.csv"
                  for m in compute.MOBILITIES]
        if compute.noise_available():
            names += ["noise_spl.csv", "noise_power.csv"]
        return names

    def _csv_text(self, name: str, table) -> str:
        """The CLI's CSV of a table under two comment lines: the configuration and the
        units of the columns (app.export.csv_metadata)."""
        from . import export

        st = self.state
        return export.csv_metadata(name, table, st.config, st.preset, self._grid(),
                                   layout.version()) + table_to_csv(table)

    def export_csv(self, name: str) -> str:
        from . import export

        if name == export.MOBILITY_VIEW_CSV:  # what the Mobility view shows (its points)
            st = self.state
            table, units, view = export.mobility_view_table(self._snapshot())
            return export.csv_metadata(name, table, st.config, st.preset, self._grid(),
                                       layout.version(), units, view) + table_to_csv(table)
        tables = compute.export_tables(self.state.key, self._grid(),
                                       self.state.shape_frequency, self.state.classical)
        return self._csv_text(name, tables[name])

    def export_zip(self, progress=None) -> bytes:
        """Every table (the CLI's), the configuration and each view as PNG and SVG in one
        zip. ``progress(done, total, what)`` is called as the files are made; the
        session is read here, so the rest may run in a thread (:meth:`_zip_download`)."""
        st = self.state
        snap = self._snapshot(phase=0.0)
        return self._zip_files(snap, st.shape_frequency, st.to_json(), self._zip_meta(),
                               progress)

    def _zip_meta(self) -> tuple:
        """What the CSV comment lines say (:meth:`_csv_text`), read on the event loop."""
        st = self.state
        return dict(st.config), st.preset, self._grid(), layout.version()

    @staticmethod
    def _zip_files(snap: dict, shape_frequency: float, config_json: str, meta: tuple,
                   progress=None) -> bytes:
        from . import export

        names = [n for n in VIEW_NAMES if n != "Noise" or compute.noise_available()]
        total = 1 + 2 * len(names)
        step = [0]

        def tick(what: str) -> None:
            step[0] += 1
            if progress is not None:
                progress(step[0], total, what)

        if progress is not None:
            progress(0, total, "tables")
        # the tables in a compute process (a monobloc track's are long to compute)
        tables = jobs.result(compute.export_tables, snap["key"], snap["grid"],
                             shape_frequency, snap["classical"])
        files: dict = {n: export.csv_metadata(n, t, *meta) + table_to_csv(t)
                       for n, t in tables.items()}
        table, units, view = export.mobility_view_table(snap)  # the chosen points
        files[export.MOBILITY_VIEW_CSV] = export.csv_metadata(
            export.MOBILITY_VIEW_CSV, table, *meta, units, view) + table_to_csv(table)
        files["configuration.json"] = config_json
        tick("tables")
        for name in names:
            data = jobs.result(compute.view_data, name, snap)
            obj, _texts = Dashboard._view(name, snap, data)
            stem = name.lower().replace(" ", "_")
            if obj is None:
                tick(name)
                tick(name)
                continue
            try:
                files[f"{stem}.png"] = export.png_bytes(obj)
                tick(f"{stem}.png")
                files[f"{stem}.svg"] = export.svg_text(obj)
                tick(f"{stem}.svg")
            except export.ExportError as exc:
                files["plots_not_exported.txt"] = str(exc)
                step[0] = 2 * (names.index(name) + 1)  # this view's parts: skipped
                tick(name)
        return export.zip_bytes(files)

    def _zip_progress(self, done: int, total: int, what: str) -> None:
        """On the event loop: the zip export's progress bar and text."""
        self.zip_progress.max = total
        self.zip_progress.value = done
        self.zip_progress.visible = done < total
        self.zip_status.object = safe.para(
            f"zip: {done} of {total} parts ({what})" if done < total else
            f"zip ready ({total} parts)")

    def _zip_download(self):
        """The zip button's callback: made in a thread with progress, the loop stays free."""
        import asyncio

        async def cb():
            doc = pn.state.curdoc
            live = doc is not None and doc.session_context is not None

            def progress(done, total, what):
                if live:
                    doc.add_next_tick_callback(partial(self._zip_progress, done, total, what))
                else:
                    self._zip_progress(done, total, what)

            st = self.state
            args = (self._snapshot(phase=0.0), st.shape_frequency, st.to_json(),
                    self._zip_meta(), progress)
            try:
                data = await asyncio.wrap_future(jobs.threads().submit(self._zip_files, *args))
            except Exception as exc:
                self.zip_progress.visible = False
                self.zip_status.object = ""
                self.export_error.object = safe.warning(f"export failed: {exc}")
                self.export_error.visible = True
                return io.BytesIO(b"")
            self.export_error.visible = False
            return io.BytesIO(data)
        return cb

    def _download(self, fn, filename_fn, label, css):
        def cb():
            try:
                data = fn()
            except Exception as exc:
                self.export_error.object = safe.warning(f"export failed: {exc}")
                self.export_error.visible = True
                return io.BytesIO(b"")
            self.export_error.visible = False
            return io.BytesIO(data.encode() if isinstance(data, str) else data)
        return pn.widgets.FileDownload(callback=cb, filename=filename_fn, label=label,
                                       button_type="light", css_classes=[css], width=140)

    def _build_tools(self) -> None:
        from . import export

        self.pin = pn.widgets.Button(name="Pin as reference", css_classes=["rm-pin"], width=140)
        self.pin.on_click(lambda e: self.state.pin())
        self.unpin = pn.widgets.Button(name="Clear reference", css_classes=["rm-unpin"],
                                       width=140)
        self.unpin.on_click(lambda e: self.state.unpin())
        self.diff_table = pn.pane.HTML(self._diff_html(), css_classes=["rm-diff"],
                                       stylesheets=[layout.TABLE_CSS])
        self.export_error = self._error_pane()
        self.table_select = pn.widgets.Select(name="Table", options=self.export_table_names(),
                                              value="dispersion.csv",
                                              css_classes=["rm-table-select"])
        csv_dl = self._download(lambda: self.export_csv(self.table_select.value),
                                "dispersion.csv", "Download CSV", "rm-dl-csv")
        self.table_select.param.watch(lambda e: setattr(csv_dl, "filename", e.new), "value")
        stem = lambda: self.active_view.lower().replace(" ", "_")  # noqa: E731
        png_dl = self._download(lambda: export.png_bytes(self.view_object(self.active_view)),
                                "view.png", "Download PNG", "rm-dl-png")
        svg_dl = self._download(lambda: export.svg_text(self.view_object(self.active_view)),
                                "view.svg", "Download SVG", "rm-dl-svg")
        self.tabs.param.watch(lambda e: (setattr(png_dl, "filename", stem() + ".png"),
                                         setattr(svg_dl, "filename", stem() + ".svg")),
                              "active")
        png_dl.filename, svg_dl.filename = stem() + ".png", stem() + ".svg"
        zip_dl = pn.widgets.FileDownload(callback=self._zip_download(),
                                         filename="railmodel_export.zip",
                                         label="Download all (zip)", button_type="light",
                                         css_classes=["rm-dl-zip"], width=150)
        self.zip_progress = pn.indicators.Progress(value=0, max=11, width=300, visible=False,
                                                   css_classes=["rm-zip-progress"])
        self.zip_status = pn.pane.HTML("", css_classes=["rm-zip-status"], margin=(0, 10))
        save = self._download(self.state.to_json, "railmodel_config.json",
                              "Save configuration", "rm-save")
        cap = inputs.max_file_bytes()
        self.load = SizedFileInput(accept=".json", css_classes=["rm-load"], max_size=cap,
                                   on_file=self._load_file,
                                   on_refused=partial(self._refused, "load", "config file"))
        self.load_error = self._error_pane()
        self.upload = SizedFileInput(accept=".csv,.txt", css_classes=["rm-upload"],
                                     max_size=cap, on_file=self._upload_measured,
                                     on_refused=partial(self._refused, "measured",
                                                        "measured decay CSV"))
        self.upload_error = self._error_pane()
        self.noise_tools.objects = [periodic_controls.cnossos_buttons(self)]
        self._sidebar = [
            self.preset,
            *self.cards.values(),
            pn.Card(pn.Row(self.fmin, self.fmax, self.nfreq), self.freq_error, self.typed,
                    self.typed_error, self.classical, self.per_wave, title="Analysis",
                    margin=(2, 0)),
            pn.Card(pn.Row(self.pin, self.unpin), self.diff_table, self.overlay_tools.panel,
                    title="Compare",
                    margin=(2, 0)),
            pn.Card(self.table_select, pn.Row(csv_dl, zip_dl), self.zip_progress,
                    self.zip_status, pn.Row(png_dl, svg_dl),
                    self.export_error, pn.Row(save),
                    pn.pane.HTML(safe.para("Load configuration (JSON):"), margin=(0, 10)),
                    self.load,
                    self.load_error,
                    pn.pane.HTML(safe.para(
                        "Measured decay (CSV: frequency_hz, decay_db_per_m[, direction]; at "
                        f"most {cap / 2 ** 20:g} MB):"), margin=(0, 10)),
                    self.upload, self.upload_error, title="Export and files",
                    margin=(2, 0)),
        ]

    def _refused(self, field: str, what: str, name: str, size: int) -> None:
        """The browser refused a file over the size cap (nothing was sent)."""
        self.state._error(field, InputError(
            what, f"{inputs.safe_name(name)} ({size / 2 ** 20:.1f} MB)",
            f"a file of at most {inputs.max_file_bytes() / 2 ** 20:g} MB (refused in the "
            "browser, nothing was sent)"))

    def _load_file(self, name: str, data: bytes) -> None:
        try:
            text = inputs.read_upload(data, name, "config file")
        except InputError as exc:
            self.state._error("load", exc)
            return
        self.state.load_json(text)

    def _upload_measured(self, name: str, data: bytes) -> None:
        try:
            self.measured = parse_measured_csv(data, name)
        except InputError as exc:
            self.state._error("measured", exc)
            return
        self.state._error("measured", None)
        self._stale.add("Decay")
        self._refresh()

    def _push_url(self) -> None:
        loc = pn.state.location
        if loc is None:
            return
        loc.search = "?" + urlencode(self.state.query())

    def start(self, wait_s: float = 0.0) -> None:
        """Apply the URL query (if any) and start the first view (computed off the loop).

        ``wait_s`` > 0 (a page being built, off the loop): wait that long for the first
        view and draw it here, into the page before its document is sent; the browser
        then gets the figures with the document (one transfer, one layout) and the loop
        does not render them (a first view's figures held the loop 0.5-0.7 s, the
        browser's request for the document waiting behind them). Later, it is drawn when
        it arrives, as every other view."""
        args = pn.state.session_args or {}
        query = {k: v[0].decode() for k, v in args.items() if v}
        if query:
            self.state.load_query(query)
            self._sync_controls()
            self._update_visibility()
        self._stale = set(VIEW_NAMES)
        self._refresh()
        job = self._pending
        if wait_s > 0 and job is not None:
            try:
                job["fut"].result(timeout=wait_s)
            except Exception:  # not ready (or failed: reported when it is drawn)
                return
            self._done(job, job["fut"])

    def __panel__(self):
        return self._layout


def _pane_sizing(name: str) -> str:
    return "fixed" if name == "Wave shapes" else "stretch_width"


def _cuton_html(cut: dict, grid: tuple) -> str:
    """The cut-on frequencies as a one-line table (in the plot range first)."""
    rows = sorted(zip(cut["frequency_hz"], cut["wave"]), key=lambda r: r[0])
    if not rows:
        return safe.para("No cut-on frequencies (free rail or no support resonance).")
    cells = "".join(f"<td><b>{safe.esc(w)}</b> {f:.4g} Hz"
                    + ("" if grid[0] <= f <= grid[1] else " (off the plot)") + "</td>"
                    for f, w in rows)
    return ('<table class="rm-table rm-cuton-table"><tr><th>cut-on</th>' + cells
            + "</tr></table>")


_SESSIONS: set = set()
_SESSIONS_LOCK = threading.Lock()


def live_sessions() -> int:
    """Dashboard sessions this process serves now."""
    with _SESSIONS_LOCK:
        return len(_SESSIONS)


def _busy_page():
    cap = inputs.max_sessions()
    return layout.busy_page(pn.pane.HTML(
        "<h2>railmodel: server busy</h2>" + safe.para(
            f"This server already serves {cap} sessions, its limit "
            f"({inputs.ENV_MAX_SESSIONS}). Please try again in a minute: a session "
            "closed in another browser tab frees its place within about 30 seconds."),
        css_classes=["rm-server-busy"], margin=20))


#: how long a page's build waits for its first view to draw it into the page (seconds)
FIRST_VIEW_WAIT_S = 1.0


def create_app():
    """A new session's page (factory for ``pn.serve``); the busy page over the cap."""
    doc = pn.state.curdoc
    if doc is not None and doc.session_context is not None:
        sid = doc.session_context.id
        with _SESSIONS_LOCK:
            full = len(_SESSIONS) >= inputs.max_sessions()
            if not full:
                _SESSIONS.add(sid)
        if full:
            return _busy_page()

        def release(_ctx, sid=sid):
            with _SESSIONS_LOCK:
                _SESSIONS.discard(sid)
        doc.on_session_destroyed(release)
    spare = _take_spare()
    if spare is not None:  # built ahead, in no document: this session's from now on
        dash, page = spare
        dash._doc = doc
    else:
        dash, page = _new_page()
    # the URL query is applied and the first view's compute starts now, not when the
    # page's socket connects, and (unless other pages wait for the gate) the first view
    # is drawn into the page here: it arrives with the document (one transfer and one
    # layout instead of two; its figures built off the loop)
    dash.start(wait_s=0.0 if gate.pages_waiting() else FIRST_VIEW_WAIT_S)
    page.dashboard = dash
    return page


_SPARE: list = []  # at most one (Dashboard, page) built ahead for the next page request
_SPARE_LOCK = threading.Lock()


def build_spare() -> None:
    """Build the next session's dashboard and page ahead, unless one waits already (the
    session gate's idle work, in a worker thread between page builds): a page request
    then only applies its URL query and starts the first view, and the page's Bokeh
    models are made (0.2-0.5 s of a 1.0-1.4 s build here, on the first plot's path). Not
    started and in no document: it computes nothing until a session takes it."""
    with _SPARE_LOCK:
        if _SPARE:
            return
    spare = _new_page()
    with _SPARE_LOCK:
        if not _SPARE:
            _SPARE.append(spare)


def _new_page() -> tuple:
    """A new (Dashboard, its page in the template), not started."""
    dash = Dashboard()
    return dash, layout.page(dash)


def _take_spare():
    with _SPARE_LOCK:
        return _SPARE.pop() if _SPARE else None


def page_shell():
    """A page like every session's, never started: the HTML shell of :mod:`app.shell`."""
    return _new_page()[1]


def warm_up(processes: bool = True) -> None:
    """Compute and render the default views once, the modes of the default FE wheel and
    the rail radiation (BEM) of the shipped profiles, so no session waits for them on its
    first click; ``processes``: start the compute processes (:mod:`app.jobs`) and warm
    them the same way."""
    import holoviews as hv

    from bokeh.document import Document

    warming = jobs.warm() if processes else []  # they start (imports) while this renders
    compute.warm_wheel()  # on disk after the first machine-wide solve (warm-cache)
    dash = Dashboard()
    for name in VIEW_NAMES:
        obj = dash.view_object(name)
        if obj is not None:
            # serialized once as a session's document is: Bokeh's first serialization
            # of each model class is slow (a first page's document took 0.94 s to send,
            # the next ones 0.13 s)
            doc = Document()
            doc.add_root(hv.render(obj, backend="bokeh"))
            doc.to_json()
    compute.warm_radiation()
    jobs.wait_warm(warming)


def serve(port: int = 5006, address: str = "127.0.0.1", num_procs: int = 1,
          allow_websocket_origin: list[str] | None = None, show: bool = False, **kwargs):
    """Start the dashboard server (blocking); ``/liveness`` answers when it is up.

    With ``num_procs`` > 1 each forked server process starts its own compute processes
    on its first computation (a pool does not survive a fork), one each unless
    ``RAILMODEL_COMPUTE_PROCS`` says otherwise."""
    if num_procs > 1:  # memory: each server process has its own compute processes
        os.environ.setdefault(jobs.ENV_PROCS, "1")
    jobs.procs_wanted(), jobs.threads()  # a wrong setting is one error now, not per view
    warm_up(processes=num_procs == 1)
    shell.install(page_shell)
    build_spare()  # the first visitor's page, ahead
    collector.start()  # the warmed server's objects, then each page: out of the GC's scans
    origins = allow_websocket_origin or [f"{address}:{port}", f"localhost:{port}",
                                         f"127.0.0.1:{port}"]
    return pn.serve(application(), port=port, address=address,
                    num_procs=num_procs, websocket_origin=origins, show=show,
                    liveness=True, **kwargs)


def application(factory=None, ahead: bool | None = None) -> dict:
    """``{"/": Bokeh application}`` of the dashboard for ``pn.serve``: the session
    factory (``create_app`` unless given) behind :class:`app.gate.SessionGate`, so new
    sessions' pages are built one at a time; ``ahead`` (default: without a factory of
    its own) builds the next page's dashboard while the gate is idle (:func:`build_spare`,
    taken by :func:`create_app`)."""
    from panel.io.application import build_applications

    apps = build_applications({"/": factory or create_app}, title="railmodel")
    apps["/"].gate = gate.SessionGate()
    apps["/"].add(apps["/"].gate)
    gate.build_off_the_loop(apps["/"], apps["/"].gate)
    gate.pull_off_the_loop()  # and the document sent to the browser is serialized there
    # the page is rendered from the HTML shell when there is one: the document gets
    # what Panel's render of its page would have given it (its stylesheets' address)
    apps["/"].gate.after_build.append(shell.prepare)
    apps["/"].gate.after_build.append(shell.hold_until_loaded)
    # the built page frozen out of the collector's scans (closed pages' cycles later)
    apps["/"].gate.after_build.append(collector.page_built)
    if ahead is None:
        ahead = factory is None
    if ahead:  # the next page's dashboard built while the gate is idle
        apps["/"].gate.idle.append(build_spare)
    return apps
