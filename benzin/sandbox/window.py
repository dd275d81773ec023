"""The glfw window: rendercanvas glue between a SandboxApp, the renderer and Dear ImGui.

Per frame (rendercanvas calls ``_draw`` and presents afterwards, so the renderer is told
``present=False``): advance app time, deliver due scripted events, apply what the app asked of the
window (vsync, size, quit), render the scene into the surface texture, draw the UI on top of the
same texture, read it back for screenshots. A frame the surface cannot show (minimised, occluded)
raises ``DrawCancelled``: rendercanvas recognises that name and skips the present quietly.

Time: real time (steps capped at MAX_STEP so a long stall never teleports the camera), or with
``fixed_dt`` tick i is at ``t = i * dt`` exactly, for reproducible captures.
"""

from __future__ import annotations

import contextlib
import os
import time

from .screenshot import read_texture_rgba, write_png
from .script import ScriptPlayer
from .stats import FrameStats

MAX_STEP = 0.25  # s: the largest real-time step (a window dragged or stalled for seconds)
EVENTS = ("key_down", "key_up", "pointer_down", "pointer_move", "pointer_up", "wheel", "resize", "close")


class DrawCancelled(Exception):
    """Raised from the draw callback to skip a frame (rendercanvas matches the class name)."""


class SandboxWindow:
    def __init__(self, app, *, max_fps: float = 0, frames: int | None = None, script=None, screenshot=None,
                 ui: bool = True, title: str = "benzin sandbox", timeout: float | None = None):
        self.app = app
        self.max_fps = float(max_fps or 0)
        self.frames = frames
        self.script = ScriptPlayer(script or [])
        self.final_screenshot = screenshot
        self.want_ui = ui
        self.title = title
        self.timeout = timeout
        self.stats = FrameStats()
        self.tick = 0
        self.failure: BaseException | None = None
        self.ui = None
        self._t0 = None
        self._closing = False

    # --- setup ----------------------------------------------------------------------------------
    def run(self) -> None:
        """Open the window and draw until Esc/close, ``frames`` frames, or an error (re-raised)."""
        os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
        os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)
        from rendercanvas.glfw import RenderCanvas, loop

        from benzin.gpu.device import default_device
        from benzin.gpu.swapchain import SwapChain
        from benzin.render.renderer import Renderer

        app = self.app
        self.device = device = default_device()
        # "fastest" is rendercanvas' continuous mode without an FPS cap (max_fps must be >= 1 there).
        mode = "fastest" if self.max_fps <= 0 else "continuous"
        self.canvas = canvas = RenderCanvas(size=app.size, title=self.title, update_mode=mode,
                                            max_fps=max(self.max_fps, 1.0), vsync=app.vsync)
        try:
            self.swapchain = SwapChain.for_canvas(device, canvas, vsync=app.vsync, usage="RENDER_ATTACHMENT|COPY_SRC")
        except Exception as exc:  # a surface without copy support: still usable, minus screenshots
            app.report_error(f"screenshots unavailable: {exc}")
            self.swapchain = SwapChain.for_canvas(device, canvas, vsync=app.vsync)
        size = self.swapchain.size if min(self.swapchain.size) > 0 else app.size
        self.renderer = Renderer(device, size, app.settings, timers=True)  # the stats panel and --report show them
        if self.want_ui:
            try:
                from .ui import SandboxUI

                self.ui = SandboxUI(app, self, device, canvas)
            except ImportError as exc:
                app.report_error(f"UI unavailable ({exc}); install benzin[app]")
        canvas.add_event_handler(self._on_event, *EVENTS)
        self._install_drop(canvas)
        canvas.request_draw(self._draw)
        if self.timeout:
            loop.call_later(self.timeout, self._on_timeout)
        loop.run()
        if self.failure is not None:
            raise self.failure

    def _install_drop(self, canvas):
        import glfw

        window = getattr(canvas, "_window", None)
        if window is None:
            return
        # rendercanvas has no drop event; glfw calls this from poll_events, on the main thread.
        glfw.set_drop_callback(window, lambda _w,
                               paths: self.app.handle_event({"event_type": "drop", "paths": list(paths)}))

    def _on_event(self, ev):
        self.app.handle_event(ev)

    def _on_timeout(self):
        if not self._closing:
            self.app.report_error(f"timed out after {self.timeout} s with {self.app.frames} frames drawn")
            self._close()

    def _close(self):
        # Closing inside the draw callback would unconfigure the surface before rendercanvas presents.
        self._closing = True
        from rendercanvas.glfw import loop

        loop.call_soon(self.canvas.close)

    # --- a frame --------------------------------------------------------------------------------
    def _draw(self):
        if self._closing:
            raise DrawCancelled()
        try:
            self._frame()
        except DrawCancelled:
            raise
        except Exception as exc:  # report once and stop, instead of rendercanvas logging it every frame
            self.failure = exc
            self._close()
            raise DrawCancelled() from exc

    def _now(self, start):
        app = self.app
        if app.fixed_dt is not None:
            return self.tick * app.fixed_dt
        if self._t0 is None:
            self._t0 = start
        return min(start - self._t0, app.time + MAX_STEP)

    def _frame(self):
        app = self.app
        start = time.perf_counter()
        now = self._now(start)
        self.tick += 1
        app.advance_to(now)
        for ev in self.script.due(now):
            app.handle_script_event(ev)
        self._apply_requests()
        if app.quit:
            self._close()
            raise DrawCancelled()
        last = self.frames is not None and app.frames + 1 >= self.frames
        tex = self.renderer.render(app.world, app.camera, self.swapchain, present=False)
        if tex is None:
            app.skipped_frames += 1
            raise DrawCancelled()
        app.size = tuple(self.swapchain.size)
        if self.ui is not None and app.show_ui:
            self.ui.draw()
        shots = list(app.screenshot_requests)
        app.screenshot_requests.clear()
        if last and self.final_screenshot:
            shots.append(self.final_screenshot)
        if shots:
            rgba = read_texture_rgba(self.device, tex)
            for path in shots:
                try:
                    app.screenshots.append(str(write_png(path, rgba)))
                    app.message = f"saved {path}"
                except Exception as exc:
                    app.report_error(f"screenshot {path} failed: {exc}")
        app.frames += 1
        self.stats.frame(start, time.perf_counter())
        if last:
            self._close()

    def _apply_requests(self):
        app, canvas = self.app, self.canvas
        if app.vsync != self.swapchain.vsync:
            self.swapchain.vsync = app.vsync
        if app.pending_size is not None:
            w, h = app.pending_size
            app.pending_size = None
            ratio = 1.0
            with contextlib.suppress(Exception):
                ratio = float(canvas.get_pixel_ratio()) or 1.0
            canvas.set_logical_size(w / ratio, h / ratio)
