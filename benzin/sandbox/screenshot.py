"""Reading the image the window shows back to the CPU and writing it as PNG.

The surface texture is configured with COPY_SRC (``SwapChain.for_canvas(usage=...)``), so the
exact pixels presented, UI included when it is shown, are what the file holds. Surface formats are
usually BGRA; PNG wants RGB.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from benzin.errors import ConfigError
from benzin.gpu.readback import read_rgba8


def read_texture_rgba(device, texture) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of an 8-bit 2D GPUTexture (blocks until the GPU is done with it)."""
    if not str(texture.format).startswith(("bgra8", "rgba8")):
        raise ConfigError(f"screenshots need an 8-bit surface, this one is {texture.format}")
    return read_rgba8(device, texture)


def write_png(path, rgba: np.ndarray) -> Path:
    import imageio.v3 as iio

    path = Path(path)
    if path.parent and not path.parent.exists():
        raise ConfigError(f"screenshot folder {path.parent} does not exist")
    iio.imwrite(path, rgba[..., :3])
    return path
