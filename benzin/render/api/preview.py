"""Any output as an 8-bit picture for eyes (notebooks, the guide's figures); never for data.

colour as is (16-bit reduced to 8), HDR tonemapped (neutral, 0 EV), depth and range from white
(nearest) to dark grey (farthest), black where nothing is, normals n/2 + 1/2, albedo sRGB-encoded,
roughness / metallic / alpha grey, ids as distinct colours from a fixed hash (0 = black).
"""

from __future__ import annotations

import numpy as np


def id_colors(ids: np.ndarray) -> np.ndarray:
    """(…, 3) uint8 colours for integer ids: a multiplicative hash, so neighbours differ; 0 is black."""
    h = (np.asarray(ids, np.uint64) * np.uint64(2654435761)) & np.uint64(0xFFFFFF)
    rgb = np.stack([(h >> np.uint64(s)) & np.uint64(255) for s in (16, 8, 0)], -1).astype(np.uint8)
    rgb = np.maximum(rgb, 40)
    rgb[np.asarray(ids) == 0] = 0
    return rgb


def preview(name: str, a: np.ndarray) -> np.ndarray:
    """(H, W, 3) uint8 (colour: (H, W, 4) with its alpha) picture of output ``name``."""
    p = _picture(name, a)
    return np.repeat(p[..., None], 3, axis=-1) if p.ndim == 2 else p


def _picture(name: str, a: np.ndarray) -> np.ndarray:
    from ...color import linear_to_srgb
    from .tonemap_cpu import tonemap

    if name == "color":
        return a if a.dtype == np.uint8 else np.round(a / 257.0).astype(np.uint8)
    if name in ("instance", "semantic"):
        return id_colors(a)

    def u8(v):
        return np.round(np.clip(v, 0.0, 1.0) * 255.0).astype(np.uint8)

    if name == "hdr":
        return u8(linear_to_srgb(tonemap(a, 0.0, "neutral")))
    if name in ("depth", "range"):
        d = np.asarray(a, np.float64)
        fin = np.isfinite(d)
        if not fin.any():
            return u8(np.zeros_like(d))
        lo, hi = d[fin].min(), d[fin].max()
        return u8(np.where(fin, 1.0 - 0.8 * (d - lo) / max(hi - lo, 1e-30), 0.0))
    if name.startswith("normal"):
        return u8(np.where(np.any(a != 0, axis=-1, keepdims=True), a * 0.5 + 0.5, 0.0))
    if name == "albedo":
        return u8(linear_to_srgb(a))
    if name == "alpha":
        return a
    return u8(a)
