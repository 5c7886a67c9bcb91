"""Dashboard controls of issues 9 and 12: the load-position slider in the bay, CNOSSOS export buttons.

The slider sets ``noise.contact_position`` (metres from a sleeper): the
mobility view draws the load there beside mid-span and above a sleeper, the
wave-shape view shows the Bloch waves there, and the noise chain puts the
wheel/rail contact there; "average over the bay" puts the noise back to
``averaged``. It is shown on periodic track only and follows the state (a
link, a loaded configuration, the text control of the key). The CNOSSOS
buttons download ``railmodel cnossos`` output (CSV, NoiseModelling JSON) of
the current configuration.
"""

from __future__ import annotations

import panel as pn

from . import compute, compute_extra, layout, safe

__all__ = ["LoadPosition", "cnossos_buttons", "KEY"]

KEY = "noise.contact_position"
#: slider steps across a bay
STEPS = 60


class LoadPosition:
    """A slider 0..d (m from a sleeper) bound to ``noise.contact_position``."""

    def __init__(self, state):
        self.state = state
        self.slider = pn.widgets.FloatSlider(
            name="Load (wheel contact) position in the bay, m from a sleeper", start=0.0,
            end=0.6, step=0.01, value=0.3, width=330, css_classes=["rm-load-position"],
            stylesheets=[layout.WRAP_CSS])
        # the user's release of the slider; Panel 1.11 also sets value_throttled when the
        # value is set from Python (sync below), which would turn "averaged" into mid-span
        self._syncing = False
        self.slider.param.watch(lambda e: self._syncing or self.set_position(e.new),
                                "value_throttled")
        self.average = pn.widgets.Button(name="Noise: average over the bay", width=190,
                                         css_classes=["rm-load-average"])
        self.average.on_click(lambda e: self.state.set_key(KEY, "averaged"))
        self.note = pn.pane.HTML("", css_classes=["rm-load-note"], margin=(0, 10),
                                 styles={"font-size": "85%"})
        self.panel = pn.Column(pn.Row(self.slider, self.average, margin=0), self.note,
                               margin=0, visible=False, css_classes=["rm-load-panel"])
        self.state.param.watch(lambda e: self.sync(), ["config"])
        self.sync()

    def set_position(self, x: float) -> None:
        """Put the load (and the noise contact) ``x`` m from a sleeper."""
        self.state.set_key(KEY, f"{float(x):.4g}")

    def sync(self) -> None:
        """Follow the state: shown on periodic track, range = the bay, value = the key."""
        key = self.state.key
        try:
            periodic = compute_extra.periodic(key)
        except Exception:  # an invalid state cannot be drawn anyway
            return
        if periodic:
            d = compute.track(key).support.sleeper_spacing
            try:
                x = compute_extra.contact_position(key)
            except Exception:
                x = None
            value = 0.5 * d if x is None else x
            self._syncing = True
            try:
                self.slider.param.update(end=d, step=d / STEPS, value=min(max(value, 0.0), d))
            finally:
                self._syncing = False
            self.note.object = safe.para(
                f"bay {d:g} m; noise: " + ("contact averaged over the bay (the mobility "
                                           "view shows mid-span and above a sleeper)"
                                           if x is None else f"contact at {x:.3g} m"))
        if self.panel.visible != periodic:
            self.panel.visible = periodic


def cnossos_buttons(dash) -> pn.Row:
    """Download buttons of the CNOSSOS-EU L_H (CSV and NoiseModelling JSON)."""
    csv_dl = dash._download(lambda: compute_extra.cnossos_csv(dash.state.key),
                            "cnossos_lh.csv", "CNOSSOS L_H (CSV)", "rm-dl-cnossos")
    json_dl = dash._download(lambda: compute_extra.cnossos_json(dash.state.key),
                             "cnossos_lh.json", "CNOSSOS L_H (JSON)", "rm-dl-cnossos-json")
    for b in (csv_dl, json_dl):
        b.width = 170
    info = pn.pane.HTML(safe.para(
        "CNOSSOS-EU transfer functions per axle, dB re 1 pW for 0 dB re 1 µm effective "
        "roughness, 24 one-third-octave bands 50 Hz - 10 kHz (frequency_hz, lh_tr_db, "
        "lh_veh_db)"), margin=(0, 10), styles={"font-size": "85%"})
    return pn.Column(pn.Row(csv_dl, json_dl, margin=0), info, margin=0,
                     css_classes=["rm-cnossos"])
