"""Tools next to the plots: mobility points and quantity, overlays, lock-axes, numeric entries.

Panel widgets only; the logic they drive lives in :mod:`app.points` and
:class:`app.state.AppState` (validated settings, carried in the URL).
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import panel as pn

from . import points

__all__ = ["MobilityChooser", "AxisLock", "figure_ranges", "restore_ranges",
           "display_round", "entry_to_si"]

#: digits a slider's value is shown with in its numeric entry
ENTRY_DIGITS = 6


def display_round(v: float) -> float:
    """A display-unit value as the numeric entry shows it (6 significant digits)."""
    return float(f"{v:.{ENTRY_DIGITS}g}")


def entry_to_si(v: float, scale: float) -> float:
    """A typed display-unit value in SI (to 12 significant digits: no 1.234e8 + 1e-8
    artefacts of the unit factor in saved files and links)."""
    return float(f"{v / scale:.12g}")


class MobilityChooser:
    """Which mobilities the Mobility view draws and in which quantity (state-backed)."""

    def __init__(self, state):
        self.state = state
        opts = {points.label(s): s for s in points.SPECS}
        self.points = pn.widgets.MultiChoice(
            name="Mobility points (force -> response)", options=opts,
            value=list(points.split(state.points)), max_items=points.MAX_POINTS,
            css_classes=["rm-mobility-points"], width=560,
            description="named points of the section (Fig. 5.1) and the wheel/rail "
                        "contact at noise.contact_offset")
        self.quantity = pn.widgets.RadioButtonGroup(
            name="Quantity", options=list(points.QUANTITIES), value=state.quantity,
            css_classes=["rm-quantity"], button_type="light")
        self.error = pn.pane.HTML("", css_classes=["rm-error"], visible=False,
                                  styles={"color": "#b00020"})
        self._syncing = False
        self.points.param.watch(self._changed, "value")
        self.quantity.param.watch(self._changed, "value")
        state.param.watch(self._sync, ["points", "quantity"])
        from . import export, safe

        self.note = pn.pane.HTML(safe.para(
            f"Export: {export.MOBILITY_VIEW_CSV} (Export and files) holds these curves, "
            "with the unit of every column"), css_classes=["rm-mobility-note"],
            margin=(0, 10), styles={"font-size": "85%"})
        self.panel = pn.Column(pn.Row(self.quantity, margin=0), self.points, self.note,
                               self.error, margin=0)

    def _changed(self, _event) -> None:
        if self._syncing:
            return
        err = self.state.set_mobility(self.quantity.value, list(self.points.value))
        if err:  # rejected (no point chosen): the widgets follow the state again
            self._sync()

    def _sync(self, *_events) -> None:
        self._syncing = True
        try:
            want = list(points.split(self.state.points))
            if list(self.points.value) != want:
                self.points.value = want
            if self.quantity.value != self.state.quantity:
                self.quantity.value = self.state.quantity
        finally:
            self._syncing = False
        text = self.state.errors.get("mobility")
        from . import safe

        self.error.object = safe.warning(text) if text else ""
        self.error.visible = bool(text)


def _figures(pane) -> list:
    """The Bokeh figures drawn by a HoloViews pane, in panel order (none if not drawn)."""
    from holoviews.plotting.bokeh.element import ElementPlot

    out, seen = [], set()
    for plot, _ in list(getattr(pane, "_plots", {}).values()):
        for p in plot.traverse(lambda p: p, [ElementPlot]):
            fig = p.handles.get("plot")
            if fig is not None and id(fig) not in seen:  # an overlay's layers share one
                seen.add(id(fig))
                out.append(fig)
    return out


def figure_ranges(pane) -> list[tuple[float, float, float, float] | None]:
    """(x start, x end, y start, y end) of each drawn figure of ``pane``."""
    out = []
    for fig in _figures(pane):
        try:
            r = (fig.x_range.start, fig.x_range.end, fig.y_range.start, fig.y_range.end)
            out.append(tuple(float(v) for v in r) if all(
                v is not None and math.isfinite(float(v)) for v in r) else None)
        except (AttributeError, TypeError, ValueError):
            out.append(None)
    return out


def restore_ranges(pane, ranges) -> None:
    """Put the figures' ranges back (same panel order as :func:`figure_ranges`)."""
    for fig, r in zip(_figures(pane), ranges):
        if r is None:
            continue
        for rng, (a, b) in ((fig.x_range, r[:2]), (fig.y_range, r[2:])):
            if (rng.start, rng.end) != (a, b):
                rng.start, rng.end = a, b


class AxisLock:
    """"Lock axes": while ticked, a view's axis ranges (as zoomed in the browser) are
    kept through every update of its data."""

    def __init__(self):
        self.widget = pn.widgets.Checkbox(name="Lock axes", value=False,
                                          css_classes=["rm-lock-axes"])

    @property
    def locked(self) -> bool:
        return bool(self.widget.value)

    @contextmanager
    def kept(self, pane):
        before = figure_ranges(pane) if self.locked else None
        yield
        if before:
            restore_ranges(pane, before)


class OverlayControls:
    """Name a new overlay, add it; choose one and remove it (app.overlays.Overlays)."""

    def __init__(self, overlays, state):
        from . import overlays as ov

        self.overlays, self.state = overlays, state
        self.name = pn.widgets.TextInput(name="Overlay name", placeholder="e.g. soft pad",
                                         max_length=ov.MAX_NAME, width=150,
                                         css_classes=["rm-overlay-name"])
        self.add = pn.widgets.Button(name="Add overlay", width=120, margin=(22, 5, 5, 5),
                                     css_classes=["rm-overlay-add"])
        self.add.on_click(lambda e: self.add_named(self.name.value))
        self.choice = pn.widgets.Select(name="Overlays", options=[], width=150,
                                        css_classes=["rm-overlay-select"])
        self.remove = pn.widgets.Button(name="Remove overlay", width=120,
                                        margin=(22, 5, 5, 5),
                                        css_classes=["rm-overlay-remove"])
        self.remove.on_click(lambda e: self.overlays.remove(self.choice.value))
        self.error = pn.pane.HTML("", css_classes=["rm-error", "rm-overlay-error"],
                                  visible=False, styles={"color": "#b00020"})
        overlays.param.watch(self._sync, ["items", "error"])
        # the state carries them in the URL: a link's overlays come in through it
        overlays.param.watch(self._to_state, ["items"])
        state.param.watch(self._from_state, ["overlays"])
        self._from_state()
        self.panel = pn.Column(pn.Row(self.name, self.add, margin=0),
                               pn.Row(self.choice, self.remove, margin=0), self.error,
                               margin=0)

    def _to_state(self, *_events) -> None:
        entries = self.overlays.entries()
        if entries != self.state.overlays:
            self.state.overlays = entries

    def _from_state(self, *_events) -> None:
        if self.state.overlays != self.overlays.entries():
            self.overlays.restore(self.state.overlays, self.state.settings())

    def add_named(self, name) -> str | None:
        name = name or f"overlay {len(self.overlays.items) + 1}"
        err = self.overlays.add(name, self.state)
        if err is None:
            self.name.value = ""
        return err

    def _sync(self, *_events) -> None:
        from . import safe

        names = self.overlays.names()
        self.choice.options = names
        if names and self.choice.value not in names:
            self.choice.value = names[-1]
        text = self.overlays.error
        self.error.object = safe.warning(text) if text else ""
        self.error.visible = bool(text)
