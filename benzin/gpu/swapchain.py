"""SwapChain: one interface over a window surface and an offscreen render target.

The renderer draws into ``acquire()`` and calls ``present()``, without caring whether the pixels go
to a rendercanvas window or stay in a texture that tests and ``benzin render`` read back. Both carry
a ``FramesInFlight`` so per-frame resources are recycled the same way in either case.

Window mode talks to any object with ``get_context("wgpu")`` and ``get_physical_size()`` (rendercanvas
canvases, wgpu-py's own canvas contexts). A size of 0 (minimised) or an "occluded" surface makes
``acquire()`` return None: the caller skips the frame instead of crashing.
"""

from __future__ import annotations

import contextlib

import numpy as np

from ..errors import GpuError
from .queues import FramesInFlight
from .readback import read_rgba8
from .texture import COPY_SRC, SAMPLED, TARGET, Texture


class SwapChain:
    """Base: size, format, vsync and frames in flight; subclasses provide the images."""

    def __init__(self, device, size, format: str, frames_in_flight: int = 3):
        self.device = device
        self._size = _check_size(device, size)
        self._format = format
        self.frames_in_flight = FramesInFlight(device.graphics_queue, frames_in_flight)
        self._vsync = True

    # --- constructors --------------------------------------------------------------------------
    @staticmethod
    def offscreen(device, size, format: str = "rgba8unorm-srgb", frames_in_flight: int = 3) -> OffscreenSwapChain:
        return OffscreenSwapChain(device, size, format, frames_in_flight)

    @staticmethod
    def for_canvas(device, canvas, vsync: bool = True, format: str | None = None, frames_in_flight: int = 3,
                   usage: str = "RENDER_ATTACHMENT") -> CanvasSwapChain:
        return CanvasSwapChain(device, canvas, vsync=vsync, format=format,
                               frames_in_flight=frames_in_flight, usage=usage)

    # --- common interface ----------------------------------------------------------------------
    @property
    def size(self) -> tuple[int, int]:
        return self._size

    @property
    def format(self) -> str:
        return self._format

    @property
    def vsync(self) -> bool:
        return self._vsync

    @vsync.setter
    def vsync(self, value: bool):
        value = bool(value)
        if value != self._vsync:
            self._vsync = value
            self._reconfigure()

    @property
    def present_mode(self) -> str:
        return "fifo" if self._vsync else "immediate"

    def acquire(self):
        raise NotImplementedError

    def present(self):
        raise NotImplementedError

    def resize(self, size):
        raise NotImplementedError

    def _reconfigure(self):
        pass


def _check_size(device, size):
    try:
        w, h = (int(size[0]), int(size[1]))
    except (TypeError, ValueError, IndexError):
        raise GpuError(f"swapchain size must be (width, height), got {size!r}") from None
    limit = device.limits.get("max-texture-dimension-2d", 8192)
    if w < 0 or h < 0 or w > limit or h > limit:
        raise GpuError(f"swapchain size {w}x{h} is outside 0..{limit}")
    return w, h


class OffscreenSwapChain(SwapChain):
    """A swap chain whose one image is a texture; ``read_pixels()`` brings it back to numpy.

    One image is enough: there is no compositor holding the previous frame, and readback waits for
    the GPU anyway. vsync only changes the reported present mode (there is no display to sync to).
    """

    def __init__(self, device, size, format="rgba8unorm-srgb", frames_in_flight=3):
        super().__init__(device, size, format, frames_in_flight)
        if 0 in self._size:
            raise GpuError(f"offscreen swapchain size must be at least 1x1, got {self._size}")
        self.texture: Texture | None = None
        self._make_texture()

    def _make_texture(self):
        if self.texture is not None:
            self.texture.destroy()
        w, h = self._size
        self.texture = Texture(self.device, w, h, self._format, usage=TARGET | COPY_SRC | SAMPLED,
                               label="offscreen swapchain")

    def acquire(self):
        return self.texture.wgpu

    def present(self):
        """Nothing to show; kept so callers need no special case."""

    def resize(self, size):
        size = _check_size(self.device, size)
        if 0 in size:
            raise GpuError(f"offscreen swapchain size must be at least 1x1, got {size}")
        if size != self._size:
            self._size = size
            self._make_texture()

    def read_pixels(self) -> np.ndarray:
        """The image as (H, W, 4) uint8 (blocks until the GPU finished drawing it)."""
        return read_rgba8(self.device, self.texture.wgpu)


class CanvasSwapChain(SwapChain):
    """A window surface through the canvas's wgpu context."""

    def __init__(self, device, canvas, vsync=True, format=None, frames_in_flight=3, usage="RENDER_ATTACHMENT"):
        # usage: e.g. "RENDER_ATTACHMENT|COPY_SRC" so a viewer can read the shown image back (screenshots)
        if not (hasattr(canvas, "get_context") and hasattr(canvas, "get_physical_size")):
            raise GpuError(f"{type(canvas).__name__} is not a canvas (needs get_context and get_physical_size)")
        self.canvas = canvas
        self.context = canvas.get_context("wgpu")
        fmt = format or self.context.get_preferred_format(device.adapter)
        super().__init__(device, canvas.get_physical_size(), fmt, frames_in_flight)
        self._vsync = bool(vsync)
        self._usage = usage
        self._current = None
        self._configure()

    def _present_infos(self):
        # The present mode is read from the present-info dict when the surface is configured
        # (rendercanvas stores vsync on the canvas and hands it to wgpu's context); update every copy.
        infos = []
        for obj in (self.context, getattr(self.context, "_wgpu_context", None)):
            info = getattr(obj, "_present_info", None)
            if isinstance(info, dict):
                infos.append(info)
        return infos

    def _check_surface(self):
        # wgpu-native aborts the whole process (a Rust panic) when a surface is configured for an
        # adapter that cannot present to it -- e.g. the GL adapter and a glfw X11 window, since GL
        # adapters only present to the surface they were created with. Ask first, fail cleanly.
        inner = getattr(self.context, "_wgpu_context", self.context)
        surface = getattr(inner, "_surface_id", None)
        if surface is None:
            return
        try:
            from wgpu.backends.wgpu_native._api import ffi, libf, new_struct_p
        except ImportError:
            return
        caps = new_struct_p("WGPUSurfaceCapabilities *")
        libf.wgpuSurfaceGetCapabilities(surface, self.device.adapter._internal, caps)
        ok = caps.formats != ffi.NULL and caps.formatCount > 0
        libf.wgpuSurfaceCapabilitiesFreeMembers(caps[0])
        if not ok:
            raise GpuError(f"the window surface cannot be presented by {self.device.name} ({self.device.backend}); "
                           "on the OpenGL backend wgpu presents only to the surface an adapter was made for: "
                           "use BENZIN_BACKEND=vulkan for windows")

    def _configure(self):
        self._check_surface()
        with contextlib.suppress(AttributeError):
            self.canvas._vsync = self._vsync
        for info in self._present_infos():
            info["vsync"] = self._vsync
        with self.device.guard("configure swapchain"):
            self.context.configure(device=self.device.wgpu, format=self._format, usage=self._usage)

    def _reconfigure(self):
        self._current = None
        self._configure()

    @property
    def present_mode(self) -> str:
        """What the surface was (or will be) configured with, mirroring wgpu-py's choice."""
        inner = getattr(self.context, "_wgpu_context", self.context)
        modes = None
        with contextlib.suppress(Exception):
            modes = inner._get_capabilities(self.device.adapter)["present_modes"]
        if not modes:
            return super().present_mode
        pref = ["fifo", "mailbox"] if self._vsync else ["immediate", "mailbox", "fifo"]
        return next((m for m in pref if m in modes), modes[0])

    def acquire(self):
        """The image to draw this frame, or None when the window has no pixels / is occluded."""
        size = tuple(int(x) for x in self.canvas.get_physical_size())
        if size[0] <= 0 or size[1] <= 0:
            self._size = size
            return None
        self._size = size  # wgpu-py's context reconfigures itself on size changes
        try:
            with self.device.guard("acquire swapchain image"):
                tex = self.context.get_current_texture()
        except Exception as exc:
            if type(exc).__name__ == "DrawCancelled":  # occluded: skip the frame
                return None
            raise
        self._current = tex
        return tex

    def present(self):
        """Show the acquired image (when rendercanvas' draw callback is not doing it for us)."""
        if self._current is None:
            return
        self._current = None
        with self.device.guard("present swapchain image"):
            if hasattr(self.context, "present"):
                self.context.present()  # a bare wgpu GPUCanvasContext
            else:
                self.context._rc_present()  # rendercanvas' context: its present hook

    def resize(self, size):
        """Follow a window resize; the surface reconfigures on the next acquire."""
        self._size = _check_size(self.device, size)
        with contextlib.suppress(Exception):
            inner = getattr(self.context, "_wgpu_context", None)
            if inner is not None and hasattr(inner, "set_physical_size"):
                inner.set_physical_size(*self._size)


__all__ = ["SwapChain", "OffscreenSwapChain", "CanvasSwapChain"]
