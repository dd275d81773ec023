"""Reading the image the window shows back to the CPU and writing it as PNG.

The surface texture is configured with COPY_SRC (``SwapChain.for_canvas(usage=...)``), so the
exact pixels presented, UI included when it is shown, are what the file holds. Surface formats are
usually BGRA; PNG wants RGB.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benzin.errors import ConfigError


def read_texture_rgba(device, texture) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of an 8-bit 2D GPUTexture (blocks until the GPU is done with it)."""
    w, h = int(texture.size[0]), int(texture.size[1])
    fmt = str(texture.format)
    if not fmt.startswith(("bgra8", "rgba8")):
        raise ConfigError(f"screenshots need an 8-bit surface, this one is {fmt}")
    # wgpu-py pads rows to 256 bytes internally and returns them with the stride asked for here.
    data = device.wgpu.queue.read_texture({"texture": texture, "mip_level": 0, "origin": (0, 0, 0)},
                                          {"offset": 0, "bytes_per_row": w * 4}, (w, h, 1))
    px = np.frombuffer(data, np.uint8).reshape(h, w, 4)
    if fmt.startswith("bgra"):
        px = px[..., [2, 1, 0, 3]]
    return np.ascontiguousarray(px)


def write_png(path, rgba: np.ndarray) -> Path:
    import imageio.v3 as iio

    path = Path(path)
    if path.parent and not path.parent.exists():
        raise ConfigError(f"screenshot folder {path.parent} does not exist")
    iio.imwrite(path, rgba[..., :3])
    return path
