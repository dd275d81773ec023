"""CPU mip chains of texture pool layers: each level box-filtered from the previous one in linear float
(sRGB colour decoded through a table, alpha kept linear) and encoded back once, so no level is re-quantised
from a quantised one. Pure numpy: the material extraction runs it on loader threads (mip_levels), the
descriptor manager on upload (mip_chain)."""

from __future__ import annotations

import numpy as np

from ..color import SRGB8_TO_LINEAR, linear_to_srgb8
from .formats import is_srgb, mip_count


def _to_linear(level: np.ndarray, fmt: str) -> np.ndarray:
    """float32 values in linear space (uint8 sRGB colour decoded through a table; alpha stays linear)."""
    if level.dtype != np.uint8:
        return level.astype(np.float32)
    if not is_srgb(fmt):
        return level.astype(np.float32) * (1.0 / 255.0)
    out = SRGB8_TO_LINEAR[level]
    if out.ndim == 3 and out.shape[2] == 4:
        out[..., 3] = level[..., 3] * (1.0 / 255.0)
    return out


def _from_linear(lin: np.ndarray, dtype, fmt: str) -> np.ndarray:
    if dtype != np.uint8:
        return lin.astype(dtype)
    if not is_srgb(fmt):
        return np.clip(lin * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if not (lin.ndim == 3 and lin.shape[2] == 4):
        return linear_to_srgb8(lin)
    out = np.empty(lin.shape, np.uint8)
    out[..., :3] = linear_to_srgb8(lin[..., :3])  # colour encoded, alpha stays linear
    out[..., 3] = np.clip(lin[..., 3] * 255.0 + 0.5, 0, 255).astype(np.uint8)
    return out


def _box2x2(src: np.ndarray) -> np.ndarray:
    """2x2 box filter of a float image (odd edges clamp)."""
    h, w = src.shape[:2]
    nh, nw = max(1, h // 2), max(1, w // 2)
    if h >= 2 and w >= 2 and h % 2 == 0 and w % 2 == 0:
        s = src
    else:
        s = src[np.minimum(np.arange(nh * 2), h - 1)][:, np.minimum(np.arange(nw * 2), w - 1)]
    return 0.25 * (s[0::2, 0::2] + s[1::2, 0::2] + s[0::2, 1::2] + s[1::2, 1::2])


def mip_levels(level0: np.ndarray, fmt: str) -> list:
    """Levels 1.. of ``level0``'s full chain, as ``upload`` would make them (no GPU: runs on any thread)."""
    h, w = level0.shape[:2]
    return list(mip_chain(np.asarray(level0), fmt, mip_count(w, h)))


def mip_chain(level0: np.ndarray, fmt: str, count: int):
    """Levels 1..count-1, each filtered from the previous one in linear float (no re-quantising)."""
    lin = _to_linear(level0, fmt)
    for _ in range(1, count):
        lin = _box2x2(lin)
        yield _from_linear(lin, level0.dtype, fmt)

