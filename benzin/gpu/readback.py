"""Reading textures back to numpy: the one copy-to-buffer path (Texture.read, swap chains, screenshots).

The copy goes through a buffer whose rows are padded to WebGPU's 256-byte ``bytes_per_row`` rule;
the padding is stripped on the CPU, so any width works. Depth formats copy their depth aspect.
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..errors import GpuError
from .formats import format_info, is_depth, mip_size


def read_texture(device, texture, layer: int = 0, mip: int = 0) -> np.ndarray:
    """One mip of one layer of a ``GPUTexture`` as (H, W[, C]) numpy (blocks until the GPU is done)."""
    fmt = str(texture.format)
    bpp, dtype, channels = format_info(fmt)
    w, h = mip_size(int(texture.size[0]), int(texture.size[1]), mip)
    row = w * bpp
    padded = (row + 255) // 256 * 256
    dev = device.wgpu
    with device.guard(f"read texture {getattr(texture, 'label', '')!r}"):
        staging = dev.create_buffer(size=padded * h, usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)
        enc = dev.create_command_encoder(label="read texture")
        src = {"texture": texture, "mip_level": mip, "origin": (0, 0, layer)}
        if is_depth(fmt):
            src["aspect"] = "depth-only"
        enc.copy_texture_to_buffer(src, {"buffer": staging, "offset": 0, "bytes_per_row": padded, "rows_per_image": h},
                                   (w, h, 1))
        dev.queue.submit([enc.finish()])
        staging.map_sync(wgpu.MapMode.READ)
        raw = np.frombuffer(staging.read_mapped(copy=True), dtype=np.uint8)
        staging.unmap()
        staging.destroy()
    out = np.ascontiguousarray(raw.reshape(h, padded)[:, :row]).view(dtype)
    return out.reshape(h, w) if channels == 1 else out.reshape(h, w, channels)


def read_rgba8(device, texture) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of an 8-bit colour ``GPUTexture`` (BGRA surfaces are reordered)."""
    fmt = str(texture.format)
    if not fmt.startswith(("bgra8", "rgba8")):
        raise GpuError(f"reading RGBA8 pixels needs an 8-bit colour texture, this one is {fmt}")
    px = read_texture(device, texture)
    return np.ascontiguousarray(px[..., [2, 1, 0, 3]] if fmt.startswith("bgra") else px)
