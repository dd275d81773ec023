"""benzin in Jupyter: an interactive view on rendercanvas' notebook canvas (jupyter_rfb).

``view(scene, size=(640, 400))`` returns a widget (put it last in a cell): drag to orbit, wheel to
zoom, shift-drag to pan. The scene is composed like everywhere else (render/api/compose.py: any
input, the lighting presets); each frame is drawn offscreen and handed to the canvas as a bitmap,
which is how the notebook canvas presents anyway. For still images, ``render_outputs(...)`` returns
a ``RenderResult`` that Jupyter shows directly (``_repr_png_``).

Needs the ``notebook`` extra (``pip install 'benzin[notebook]'``: jupyter_rfb).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError


class Orbit:
    """A camera orbiting ``target``: yaw/pitch (radians) and distance; the camera's own lens is kept."""

    def __init__(self, camera, target):
        self.camera = camera
        self.target = np.asarray(target, np.float64)
        offset = np.asarray(camera.position, np.float64) - self.target
        self.distance = float(np.linalg.norm(offset)) or 1.0
        self.yaw = math.atan2(offset[0], offset[2])
        self.pitch = math.asin(max(-1.0, min(1.0, offset[1] / self.distance)))
        self.apply()

    def apply(self):
        cp = math.cos(self.pitch)
        eye = self.target + self.distance * np.array([math.sin(self.yaw) * cp, math.sin(self.pitch),
                                                      math.cos(self.yaw) * cp])
        self.camera.look_at(eye, self.target)

    def rotate(self, dx: float, dy: float):
        self.yaw -= dx * 0.01
        self.pitch = max(-1.5, min(1.5, self.pitch + dy * 0.01))
        self.apply()

    def zoom(self, steps: float):
        self.distance *= 1.1 ** steps
        self.apply()

    def pan(self, dx: float, dy: float):
        s = self.distance * 0.002
        self.target = self.target - self.camera.right * dx * s + self.camera.up * dy * s
        self.apply()


class NotebookView:
    """The widget (``.canvas``) and what drives it; ``frame()`` is the last image drawn."""

    def __init__(self, scene, size=(640, 400), *, lighting="default", env=None, settings=None, camera=None):
        try:
            from rendercanvas.jupyter import RenderCanvas
        except ImportError:
            raise ConfigError("the notebook view needs jupyter_rfb: pip install 'benzin[notebook]'") from None
        from ..render.api.compose import compose, scene_bounds
        from ..render.api.render import auto_camera
        from ..render.renderer import Renderer

        self.composition = compose(scene, lighting, env)
        self.world = self.composition.world
        self.renderer = Renderer(None, size, settings, timers=False)
        self.camera = camera if camera is not None else auto_camera(self.world, size)
        lo, hi = scene_bounds(self.world)
        self.orbit = Orbit(self.camera, (lo + hi) / 2)
        self.canvas = RenderCanvas(size=size, title="benzin")
        self.context = self.canvas.get_context("bitmap")
        self._last = None
        self._drag = None
        self.canvas.add_event_handler(self._on_event, "pointer_down", "pointer_move", "pointer_up", "wheel")
        self.canvas.request_draw(self._draw)

    def _draw(self):
        w, h = self.canvas.get_physical_size()
        if w < 1 or h < 1:
            return
        if (w, h) != tuple(self.renderer.size):
            self.renderer.resize((w, h))
        self.renderer.render(self.world, self.camera)
        self._last = self.renderer.read(("color",))["color"]
        self.context.set_bitmap(self._last)

    def _on_event(self, event):
        kind = event["event_type"]
        if kind == "pointer_down":
            self._drag = (event["x"], event["y"], "Shift" in event.get("modifiers", ()))
        elif kind == "pointer_up":
            self._drag = None
        elif kind == "pointer_move" and self._drag is not None:
            x0, y0, pan = self._drag
            dx, dy = event["x"] - x0, event["y"] - y0
            (self.orbit.pan if pan else self.orbit.rotate)(dx, dy)
            self._drag = (event["x"], event["y"], pan)
            self.canvas.request_draw()
        elif kind == "wheel":
            self.orbit.zoom(np.sign(event.get("dy", 0.0)))
            self.canvas.request_draw()

    def frame(self) -> np.ndarray | None:
        """The last frame drawn, (H, W, 4) uint8."""
        return self._last

    def _ipython_display_(self):
        from IPython.display import display

        display(self.canvas)


def view(scene, size=(640, 400), **kw) -> NotebookView:
    """An interactive view of ``scene`` for a notebook cell (see the module docstring)."""
    return NotebookView(scene, size, **kw)
