"""The tonemappers and sRGB encode in numpy (float64): the reference the GPU passes are tested
against, and the path for 16-bit PNGs (quantising after a float tonemap keeps all 16 bits)."""

from __future__ import annotations

import numpy as np

from ...color import linear_to_srgb

ACES_IN = np.array([[0.59719, 0.35458, 0.04823], [0.07600, 0.90834, 0.01566], [0.02840, 0.13383, 0.83777]])
ACES_OUT = np.array([[1.60475, -0.53108, -0.07367], [-0.10208, 1.10813, -0.00605], [-0.00327, -0.07276, 1.07602]])


def aces_hill(c):
    v = c @ ACES_IN.T
    a = v * (v + 0.0245786) - 0.000090537
    b = v * (0.983729 * v + 0.4329510) + 0.238081
    return np.clip((a / b) @ ACES_OUT.T, 0.0, 1.0)


def pbr_neutral(color):
    start, desat = 0.8 - 0.04, 0.15
    c = np.array(color, dtype=np.float64)
    x = c.min(axis=-1, keepdims=True)
    offset = np.where(x < 0.08, x - 6.25 * x * x, 0.04)
    c = c - offset
    peak = c.max(axis=-1, keepdims=True)
    d = 1.0 - start
    new_peak = 1.0 - d * d / (peak + d - start)
    g = 1.0 - 1.0 / (desat * (peak - new_peak) + 1.0)
    compressed = c * (new_peak / np.maximum(peak, 1e-30))
    compressed = compressed * (1 - g) + new_peak * g
    return np.clip(np.where(peak < start, c, compressed), 0.0, 1.0)


def tonemap(hdr, exposure_ev: float = 0.0, op: str = "none"):
    """Scene-referred ``hdr`` x 2^EV, then the operator. Clamped to [0, 65504] as the GPU's pre-exposed
    HDR target is (common_output.wgsl), so no EV makes an operator overflow (Inf / Inf in ACES)."""
    with np.errstate(over="ignore"):
        c = np.clip(np.asarray(hdr, np.float64) * np.exp2(float(exposure_ev)), 0.0, 65504.0)
    if op == "reinhard":
        return c / (1.0 + c)
    if op == "aces":
        return aces_hill(c)
    if op == "neutral":
        return pbr_neutral(c)
    return np.clip(c, 0.0, 1.0)


def tonemap_to_srgb16(hdr, settings) -> np.ndarray:
    return np.round(linear_to_srgb(tonemap(hdr, settings.exposure, settings.tonemap)) * 65535).astype(np.uint16)
