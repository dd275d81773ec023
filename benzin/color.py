"""The sRGB transfer functions (IEC 61966-2-1), the one home every layer uses (numpy, float64 math).

``srgb_to_linear`` decodes display-encoded values in [0, 1] (8-bit colours / 255, file colours, LDR
images); ``linear_to_srgb`` encodes. ``SRGB8_TO_LINEAR`` is the decode of every 8-bit code as a
float32 lookup table (texture mips are filtered in linear space). The WGSL twins are in
wgsl/common_output.wgsl.
"""

from __future__ import annotations

import numpy as np


def srgb_to_linear(c):
    """sRGB-encoded values (clamped to [0, 1]) -> linear, float64."""
    x = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c):
    """Linear values (clamped to [0, 1]) -> sRGB-encoded, float64."""
    x = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, x * 12.92, 1.055 * np.power(x, 1 / 2.4) - 0.055)


SRGB8_TO_LINEAR = srgb_to_linear(np.arange(256) / 255.0).astype(np.float32)
