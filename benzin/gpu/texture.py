"""Textures: 2D, 2D arrays and cubes, with mips, a view cache, upload and readback to numpy (readback.py)."""

from __future__ import annotations

import itertools

import numpy as np
import wgpu

from ..errors import GpuError
from .formats import bytes_per_texel, format_info, is_depth, mip_count, mip_size
from .readback import read_texture

_ids = itertools.count(1)

SAMPLED = wgpu.TextureUsage.TEXTURE_BINDING
STORAGE = wgpu.TextureUsage.STORAGE_BINDING
TARGET = wgpu.TextureUsage.RENDER_ATTACHMENT
COPY_SRC = wgpu.TextureUsage.COPY_SRC
COPY_DST = wgpu.TextureUsage.COPY_DST


def check_size(device, width: int, height: int, label: str):
    limit = device.limits.get("max-texture-dimension-2d", 8192)
    if not (isinstance(width, (int, np.integer)) and isinstance(height, (int, np.integer))):
        raise GpuError(f"texture {label!r}: size must be integers, got {width}x{height}")
    if width < 1 or height < 1:
        raise GpuError(f"texture {label!r}: size {width}x{height} must be at least 1x1")
    if width > limit or height > limit:
        raise GpuError(f"texture {label!r}: size {width}x{height} exceeds the device limit {limit}")


class Texture:
    """A GPU texture. ``dimension`` is "2d", "2d-array" or "cube" (6 layers)."""

    def __init__(self, device, width, height, format, usage=SAMPLED | COPY_DST, mips: int = 1, layers: int = 1,
                 dimension: str = "2d", label: str = "texture", view_formats=()):
        check_size(device, width, height, label)
        format_info(format)
        if dimension == "cube":
            layers = 6 if layers == 1 else layers
            if layers % 6:
                raise GpuError(f"texture {label!r}: a cube needs a multiple of 6 layers, got {layers}")
        max_layers = device.limits.get("max-texture-array-layers", 256)
        if layers > max_layers:
            raise GpuError(f"texture {label!r}: {layers} layers exceed the device limit {max_layers}")
        mips = min(int(mips), mip_count(width, height)) if mips else mip_count(width, height)
        self.device = device
        self.width, self.height = int(width), int(height)
        self.format = format
        self.usage = usage
        self.mips = mips
        self.layers = layers
        self.dimension = dimension
        self.label = label
        self.uid = next(_ids)
        self._views = {}
        # A copy of layer 0 / mip 0 already riding in the frame that drew it (the renderer's read-ahead,
        # render/read_ahead.py): a callable giving its pixels, or None once a later frame was submitted; taken by
        # the next read(). Uploads clear it; code writing the texture outside benzin's frames must set it to None.
        self.pending_read = None
        self.reads = 0  # read() calls so far (what the read-ahead predicts from)
        with device.guard(f"create texture {label!r}"):
            self.wgpu = device.wgpu.create_texture(
                label=label, size=(self.width, self.height, layers), format=format, usage=usage,
                mip_level_count=mips, dimension="2d", view_formats=list(view_formats),
            )

    @property
    def size(self):
        return self.width, self.height

    @property
    def nbytes(self) -> int:
        """Bytes of all mips and layers (what the texture costs in GPU memory, before driver padding)."""
        total = 0
        for level in range(self.mips):
            w, h = mip_size(self.width, self.height, level)
            total += w * h * bytes_per_texel(self.format)
        return total * self.layers

    def view(self, dimension: str | None = None, base_mip: int = 0, mip_count: int | None = None,
             base_layer: int = 0, layer_count: int | None = None, format: str | None = None):
        """A cached ``GPUTextureView``; one wgpu object per distinct view description."""
        if dimension is None:
            dimension = {"2d": "2d" if self.layers == 1 else "2d-array", "2d-array": "2d-array",
                         "cube": "cube"}[self.dimension]
        key = (dimension, base_mip, mip_count, base_layer, layer_count, format)
        v = self._views.get(key)
        if v is None:
            kw = dict(dimension=dimension, base_mip_level=base_mip, base_array_layer=base_layer,
                      mip_level_count=mip_count if mip_count is not None else self.mips - base_mip,
                      array_layer_count=layer_count if layer_count is not None
                      else (1 if dimension == "2d" else self.layers - base_layer))
            if format is not None:
                kw["format"] = format
            if is_depth(self.format):
                kw["aspect"] = "depth-only"
            with self.device.guard(f"view of texture {self.label!r}"):
                v = self._views[key] = self.wgpu.create_view(label=f"{self.label} view", **kw)
        return v

    def upload(self, array, layer: int = 0, mip: int = 0):
        """Write ``array`` (H, W[, C]) into one mip of one layer; dtype must match the format."""
        self.pending_read = None  # (a copy made before this write would be stale)
        bpp, dtype, channels = format_info(self.format)
        w, h = mip_size(self.width, self.height, mip)
        data = np.ascontiguousarray(array)
        expect = (h, w) if channels == 1 else (h, w, channels)
        if data.shape != expect and not (channels == 1 and data.shape == (h, w, 1)):
            raise GpuError(f"texture {self.label!r}: upload of shape {data.shape} into mip {mip} needs {expect}")
        if data.dtype != np.dtype(dtype) and not (dtype == np.uint32 and data.dtype.itemsize == 4):
            data = data.astype(dtype)
        if not (0 <= layer < self.layers and 0 <= mip < self.mips):
            raise GpuError(f"texture {self.label!r}: layer {layer} / mip {mip} out of range")
        with self.device.guard(f"upload texture {self.label!r}"):
            self.device.wgpu.queue.write_texture(
                {"texture": self.wgpu, "mip_level": mip, "origin": (0, 0, layer)},
                data, {"offset": 0, "bytes_per_row": w * bpp, "rows_per_image": h}, (w, h, 1),
            )

    def upload_layers(self, array, mip: int = 0):
        """Write every layer of one mip from ``array`` (layers, H, W, C) in one copy (cube levels)."""
        self.pending_read = None
        bpp, dtype, channels = format_info(self.format)
        w, h = mip_size(self.width, self.height, mip)
        data = np.ascontiguousarray(array, dtype=dtype)
        if data.shape != (self.layers, h, w, channels):
            raise GpuError(f"texture {self.label!r}: upload of shape {data.shape} into mip {mip} needs "
                           f"{(self.layers, h, w, channels)}")
        with self.device.guard(f"upload texture {self.label!r}"):
            self.device.wgpu.queue.write_texture(
                {"texture": self.wgpu, "mip_level": mip, "origin": (0, 0, 0)},
                data, {"offset": 0, "bytes_per_row": w * bpp, "rows_per_image": h}, (w, h, self.layers))

    def read(self, layer: int = 0, mip: int = 0) -> np.ndarray:
        """Read one mip of one layer back to numpy (blocking), shape (H, W[, C])."""
        if not (0 <= layer < self.layers and 0 <= mip < self.mips):
            raise GpuError(f"texture {self.label!r}: layer {layer} / mip {mip} out of range")
        self.reads += 1
        pending, self.pending_read = self.pending_read, None
        px = pending() if pending is not None and layer == 0 and mip == 0 else None
        return px if px is not None else read_texture(self.device, self.wgpu, layer, mip)

    def destroy(self):
        self.pending_read = None
        self._views.clear()
        self.wgpu.destroy()

    def __repr__(self):
        return f"<Texture {self.label!r} {self.width}x{self.height}x{self.layers} {self.format} mips={self.mips}>"
