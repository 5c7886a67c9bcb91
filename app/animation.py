"""The wave-shape animation, played in the browser (no server round trip per frame).

A wave's outline at phase p is ``outline + k Re(u e^{ip})`` (:func:`app.views.shapes_plot`),
so every frame follows from three arrays per path: the outline and the real and
imaginary parts of the scaled displacement. :func:`shape_frames` gives them
once (when Play is pressed, and again if the shapes change while playing);
:class:`ShapeAnimator` computes each frame in the browser and writes it into the
drawn Bokeh sources with ``sync: false`` (nothing goes back to the server). It
stops when the browser tab is hidden or the Wave-shapes tab is not shown, and
tells the server the phase it stopped at (one message), so the server-drawn
plot and a PNG export show the same phase.
"""

from __future__ import annotations

import numpy as np
import panel as pn
import param

__all__ = ["ShapeAnimator", "shape_frames", "frame_xy", "tag_sources", "overlay_source",
           "FRAMES_PER_CYCLE", "ROUND_M"]

FRAMES_PER_CYCLE = 24
#: the frame data are rounded to this many metres (1 µm: a pixel of the plot is ~1 mm)
ROUND_M = 1e-6
_DECIMALS = 6


def _scale(u: np.ndarray, height: float, scale: float) -> float:
    peak = float(np.max(np.abs(u))) or 1.0
    return scale * 0.15 * height / peak


def _r(a) -> list:
    return np.round(np.asarray(a, float), _DECIMALS).tolist()


def _path(name: str, outline: int, u, k) -> dict:
    return {"name": name, "o": outline, "xr": _r(k * u[:, 1].real),
            "xi": _r(k * u[:, 1].imag), "yr": _r(-k * u[:, 0].real),
            "yi": _r(-k * u[:, 0].imag)}


def overlay_source(name: str, j: int) -> str:
    """The source name of named overlay ``name``'s displaced outline in panel ``j``."""
    return f"rm-anim-ov-{j}-{name}"


def shape_frames(s: dict, scale: float, ref: dict | None = None, overlays=()) -> dict:
    """The animation data of :func:`app.compute.shapes` results: one entry per drawn
    displaced path (source name, outline and scaled displacement parts), in the
    scaling of :func:`app.views.shapes_plot`; ``overlays``: [(name, shapes)] of the
    named overlays (:mod:`app.overlays`), each drawn in the panels of its waves."""
    y, z = np.asarray(s["y"]), np.asarray(s["z"])
    h = float(np.ptp(y))
    outlines = [[_r(z), _r(-y)]]  # (x0, y0) of the plot: z right, y up
    others = ([] if ref is None else [("ref", ref)]) + list(overlays)
    for _, o in others:
        outlines.append([_r(o["z"]), _r(-np.asarray(o["y"]))])
    paths = []
    for j, lab in enumerate(s["labels"]):
        u = s["u"][j]
        paths.append(_path(f"rm-anim-{j}", 0, u, _scale(u, h, scale)))
        for m, (name, o) in enumerate(others, start=1):
            if lab in o["labels"]:
                uo = o["u"][o["labels"].index(lab)]
                src = f"rm-anim-ref-{j}" if ref is not None and m == 1 else \
                    overlay_source(name, j)
                paths.append(_path(src, m, uo, _scale(uo, float(np.ptp(o["y"])), scale)))
    return {"outlines": outlines, "paths": paths, "n": FRAMES_PER_CYCLE}


def frame_xy(frames: dict, i: int, phase: float) -> tuple[np.ndarray, np.ndarray]:
    """Frame of path ``i`` at ``phase`` (rad), closed, as the browser computes it."""
    path = frames["paths"][i]
    x0, y0 = (np.asarray(a) for a in frames["outlines"][path["o"]])
    c, sn = np.cos(phase), np.sin(phase)
    x = x0 + np.asarray(path["xr"]) * c - np.asarray(path["xi"]) * sn
    y = y0 + np.asarray(path["yr"]) * c - np.asarray(path["yi"]) * sn
    return np.append(x, x[:1]), np.append(y, y[:1])


def tag_sources(pane) -> int:
    """Name the Bokeh sources of the displaced outlines of a drawn Wave-shapes pane
    (``rm-anim-<j>``, the reference's ``rm-anim-ref-<j>``) so the browser finds them;
    the number named."""
    from holoviews.plotting.bokeh.element import OverlayPlot

    def label(sp) -> str:
        try:
            return str(sp.hmap.last.label or "")
        except AttributeError:
            return ""

    n = 0
    for plot, _ in list(getattr(pane, "_plots", {}).values()):
        for j, op in enumerate(plot.traverse(lambda p: p, [OverlayPlot])):
            subs = list(op.subplots.values())
            last = len(subs) - 1
            names = {last: f"rm-anim-{j}"}
            labels = [label(sp) for sp in subs]
            # between the undeformed outline (first) and this track's path (last): the
            # named overlays' paths (labelled with their names), then the reference's
            plain = [i for i in range(1, last) if not labels[i]]
            if plain:
                names[plain[-1]] = f"rm-anim-ref-{j}"
            for i in range(1, last):
                if labels[i]:
                    names[i] = overlay_source(labels[i], j)
            for i, name in names.items():
                src = subs[i].handles.get("source")
                if src is not None:
                    if src.name != name:
                        src.name = name
                    n += 1
    return n


class ShapeAnimator(pn.custom.JSComponent):
    """Play/Stop of the wave-shape animation; frames computed in the browser."""

    playing = param.Boolean(default=False, doc="the animation runs in the browser")
    frames = param.Dict(default={}, doc="shape_frames() data (sent when playing starts)")
    phase = param.Number(default=0.0, doc="phase (deg) the browser stopped at")
    interval = param.Integer(default=80, bounds=(20, 1000), doc="ms per frame")

    _esm = """
    export function render({ model, el }) {
      const btn = document.createElement("button");
      btn.className = "rm-anim-play";
      btn.style.cssText = "padding: 4px 12px; margin-right: 8px";
      const label = document.createElement("span");
      label.className = "rm-anim-phase";
      el.appendChild(btn); el.appendChild(label);
      let timer = null, frame = 0, ticks = 0;
      el.dataset.ticks = "0";
      el.dataset.playing = "0";
      const TWO_PI = 2 * Math.PI;
      // the frames, read from the model once per change (each read of model.frames
      // converts the whole dict)
      let F = model.frames, found = null;
      function sources(name) {  // looked up once per frames (and per cycle: a redraw)
        if (found === null || frame === 0) {
          found = new Map();
          for (const d of (window.Bokeh ? window.Bokeh.documents : []))
            for (const m of d.all_models)
              if (typeof m.name === "string" && m.name.startsWith("rm-anim-") &&
                  m.data !== undefined) {
                if (!found.has(m.name)) found.set(m.name, []);
                found.get(m.name).push(m);
              }
        }
        return found.get(name) || [];
      }
      function draw(phase) {
        const f = F;
        if (!f || !f.paths || !f.paths.length) return false;  // frames not here yet
        const c = Math.cos(phase), s = Math.sin(phase);
        for (const p of f.paths) {
          const [x0, y0] = f.outlines[p.o];
          const n = x0.length, xs = new Float64Array(n + 1), ys = new Float64Array(n + 1);
          for (let i = 0; i < n; i++) {
            xs[i] = x0[i] + p.xr[i] * c - p.xi[i] * s;
            ys[i] = y0[i] + p.yr[i] * c - p.yi[i] * s;
          }
          xs[n] = xs[0]; ys[n] = ys[0];
          for (const src of sources(p.name))  // sync: false -- nothing goes to the server
            src.setv({data: {...src.data, xs: [xs], ys: [ys]}}, {sync: false});
        }
        return true;
      }
      function show() {
        btn.textContent = timer ? "■ Stop" : "▶ Play";
        const n = (F && F.n) || 24;
        label.textContent = "phase " + Math.round(360 * frame / n) + "°";
      }
      function hidden() { return document.hidden || el.offsetParent === null; }
      function tick() {
        if (hidden()) { stop(); return; }
        const n = (F && F.n) || 24;
        const next = (frame + 1) % n;
        if (draw(TWO_PI * next / n)) {
          frame = next; ticks += 1; el.dataset.ticks = String(ticks);
          window.rmAnimationFrames = (window.rmAnimationFrames || 0) + 1;  // tests read it
        }
        show();
      }
      function start() {
        if (timer) return;
        timer = setInterval(tick, model.interval);
        el.dataset.playing = "1";
        if (!model.playing) model.playing = true;
        show();
      }
      function stop() {
        if (timer) clearInterval(timer);
        const was = timer !== null;
        timer = null;
        el.dataset.playing = "0";
        if (was || model.playing) {
          const n = (F && F.n) || 24;
          model.phase = 360 * frame / n;
          model.playing = false;
        }
        show();
      }
      model.on("frames", () => { F = model.frames; found = null; });
      btn.addEventListener("click", () => { timer ? stop() : start(); });
      model.on("playing", () => { if (model.playing) start(); else if (timer) stop(); });
      document.addEventListener("visibilitychange", () => { if (document.hidden) stop(); });
      show();
    }
    """

    def __init__(self, frames_for=None, on_stop=None, **params):
        super().__init__(**params)
        self._frames_for, self._on_stop, self._seq = frames_for, on_stop, 0
        self.param.watch(self._played, "playing")

    def send_frames(self) -> None:
        """Send the current shapes' frames (Play pressed, or the shapes changed)."""
        if self._frames_for is None:
            return
        try:
            data = self._frames_for()
        except Exception:  # shapes that cannot be computed: nothing to play
            data = None
        self._seq += 1  # a new dict each time: sent even if the shapes are the same
        self.frames = {**(data or {"paths": [], "n": FRAMES_PER_CYCLE}), "seq": self._seq}

    def shapes_changed(self) -> None:
        """The drawn shapes changed: new frames if playing, else the old ones dropped
        (a later Play waits for fresh frames rather than showing stale ones)."""
        if self.playing:
            self.send_frames()
        elif self.frames:
            self.frames = {}

    def _played(self, event) -> None:
        if event.new:
            self.send_frames()
        elif self._on_stop is not None:
            self._on_stop(float(self.phase))
