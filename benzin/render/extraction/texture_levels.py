"""A material image as the GPU gets it: resized to power-of-two sides and its whole mip chain, made once.

``texture_chain(pixels, limit, srgb)`` -> (level 0, format, levels 1..): ``prepare_image`` (the resize)
and ``gpu.mips.mip_levels`` (the chain, filtered in linear float), or the same arrays from the disk
cache (``benzin.cache`` namespace ``texture-levels``): on a CPU adapter the chains of DamagedHelmet's
five 2048² images cost ~1.6 CPU s of a first frame. The key is the pixels' SHA-256 (so an edited image
is a new entry), their shape, the size limit, the format and ``FORMAT`` (bump it when the resize or the
mip filter changes). An entry is used only when it holds exactly the levels this image's chain has,
each of the right shape and dtype; anything else is rebuilt and written again. Images under
``MIN_PIXELS`` are filtered every time (cheaper than a file); the namespace is bounded (``MAX_BYTES``).
"""

from __future__ import annotations

import numpy as np

from ...cache import DiskCache, content_digest, key_text
from ...scene.gltf.image_cache import MIN_PIXELS
from ...color import linear_to_srgb, srgb_to_linear
from ...gpu.formats import mip_count
from ...gpu.mips import mip_levels

FORMAT = 1
MAX_BYTES = 1 << 29  # ~75 chains of 2048² (5.3 MB of mips each) plus resized level 0s
_DISK = DiskCache("texture-levels", max_bytes=MAX_BYTES)  # (no I/O until used: the folder is resolved per access)


def texture_chain(pixels: np.ndarray, limit: int, srgb: bool) -> tuple:
    """(level 0, wgpu format, [levels 1..]) of an (H, W, 4) uint8 image; see the module docstring."""
    fmt = "rgba8unorm-srgb" if srgb else "rgba8unorm"
    h, w = pixels.shape[:2]
    tw, th = _pow2(w, limit), _pow2(h, limit)
    if h * w < MIN_PIXELS and tw * th < MIN_PIXELS:
        data = prepare_image(pixels, limit, srgb)
        return data, fmt, mip_levels(data, fmt)
    pixels = np.ascontiguousarray(pixels)
    key = key_text("texture-levels", FORMAT, _pillow(), fmt, limit, list(pixels.shape), str(pixels.dtype),
                   content_digest(pixels))
    resized = (tw, th) != (w, h)
    shapes = [(max(1, th >> i), max(1, tw >> i), 4) for i in range(mip_count(tw, th))]
    arrays = _DISK.get_arrays(key, names=[f"l{i}" for i in range(0 if resized else 1, len(shapes))])
    if arrays is not None and _valid(arrays, shapes, resized):
        data = arrays["l0"] if resized else pixels
        return data, fmt, [arrays[f"l{i}"] for i in range(1, len(shapes))]
    data = prepare_image(pixels, limit, srgb)
    levels = mip_levels(data, fmt)
    kept = {f"l{i}": lv for i, lv in enumerate(levels, start=1)}
    if resized:
        kept["l0"] = data
    _DISK.put_arrays(key, kept)
    return data, fmt, levels


def _pillow() -> str:
    """Pillow's version (its Lanczos/bilinear filters make the resized level 0), without importing it."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("pillow")
    except PackageNotFoundError:
        return "none"


def _valid(arrays: dict, shapes: list, resized: bool) -> bool:
    names = {f"l{i}" for i in range(0 if resized else 1, len(shapes))}
    if set(arrays) != names:
        return False
    return all(arrays[f"l{i}"].dtype == np.uint8 and arrays[f"l{i}"].shape == shapes[i] for i in
               range(0 if resized else 1, len(shapes)))


def _pow2(n: int, limit: int) -> int:
    p = 1 << max(0, int(round(np.log2(max(n, 1)))))
    return int(min(max(p, 4), limit))


_SRGB_DECODE = srgb_to_linear(np.arange(256) / 255.0).astype(np.float32)


def prepare_image(pixels: np.ndarray, limit: int, srgb: bool = False) -> np.ndarray:
    """RGBA8 image resized to power-of-two sides, contiguous.

    Resampling is a weighted average, so it is done on linear values: sRGB-encoded colour (base
    colour, emissive) is decoded first and encoded again after (averaging encoded values darkens
    every mixed texel: a black/white checkerboard would average to 0.21 instead of 0.5). Each axis
    that shrinks uses Lanczos (anti-aliasing); an axis that grows uses the triangle filter, whose
    samples are the GPU's bilinear interpolation of the original texels (Lanczos would ring).
    """
    from PIL import Image as PILImage  # only a resize needs it (a warm first frame imports no decoder)

    h, w = pixels.shape[:2]
    tw, th = _pow2(w, limit), _pow2(h, limit)
    if (tw, th) == (w, h):
        return np.ascontiguousarray(pixels)
    values = pixels.astype(np.float32) * np.float32(1 / 255)
    if srgb:
        values[..., :3] = np.take(_SRGB_DECODE, pixels[..., :3])
    fx, fy = (PILImage.LANCZOS if new < old else PILImage.BILINEAR for old, new in ((w, tw), (h, th)))
    if fx == fy or h == th or w == tw:
        values = _resample(values, (tw, th), fx if w != tw else fy)
    else:
        values = _resample(_resample(values, (tw, h), fx), (tw, th), fy)
    if srgb:
        values[..., :3] = linear_to_srgb(values[..., :3])
    return np.ascontiguousarray(np.clip(np.round(values * 255.0), 0, 255).astype(np.uint8))


def _resample(values: np.ndarray, size, resample) -> np.ndarray:
    """Resize float (H, W, C) values to ``size`` (w, h), per channel in PIL's float mode (no 8-bit steps)."""
    from PIL import Image as PILImage

    chans = [np.asarray(PILImage.fromarray(np.ascontiguousarray(values[..., c]), "F").resize(size, resample))
             for c in range(values.shape[2])]
    return np.stack(chans, -1)
