"""The frame's colour target: a benzin Texture, a SwapChain, a raw GPUTexture, or (none given) an
offscreen texture kept from frame to frame (remade only when the size or the format it needs changes)."""

from __future__ import annotations

from ..errors import ConfigError
from ..gpu.texture import COPY_SRC, SAMPLED, STORAGE, TARGET, Texture


class OutputTarget:
    """Resolves what ``Renderer.render`` is given to draw into; owns the offscreen texture."""

    def __init__(self, device):
        self.device = device
        self.offscreen = None

    def offscreen_texture(self, size, compute_tonemap: bool):
        fmt = "rgba8unorm" if compute_tonemap else "rgba8unorm-srgb"
        t = self.offscreen
        if t is None or t.size != size or t.format != fmt:
            if t is not None:
                t.destroy()
            usage = TARGET | SAMPLED | COPY_SRC | (STORAGE if compute_tonemap else 0)
            t = self.offscreen = Texture(self.device, size[0], size[1], fmt, usage, label="offscreen output")
        return t

    def resolve(self, target, size, resize, compute_tonemap: bool = False):
        """(object, format, storage-capable) of the output; None when a window is not drawable. A target of
        another size than ``size`` calls ``resize(its size)`` first; ``compute_tonemap``: the offscreen
        texture is written by the compute tonemap (a storage rgba8unorm)."""
        if target is None:
            t = self.offscreen_texture(size, compute_tonemap)
            return t, t.format, t.format == "rgba8unorm"
        if isinstance(target, Texture):
            if target.size != size:
                resize(target.size)
            return target, target.format, bool(target.usage & STORAGE) and target.format == "rgba8unorm"
        if hasattr(target, "acquire"):  # a SwapChain
            tex = target.acquire()
            if tex is None:
                return None
            target_size = tuple(target.size)
            if target_size != size:
                resize(target_size)
            return tex, target.format, False
        if hasattr(target, "create_view") and hasattr(target, "format"):  # raw GPUTexture
            target_size = (target.size[0], target.size[1])
            if target_size != size:
                resize(target_size)
            return target, target.format, False
        raise ConfigError(f"render target must be a Texture, a SwapChain or a GPUTexture, got {type(target).__name__}")

    def release(self):
        if self.offscreen is not None:
            self.offscreen.destroy()
            self.offscreen = None
