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


def _srgb8_reference(x32: np.ndarray) -> np.ndarray:
    """What texture mips store for float32 linear ``x32``: the float64 encode, stored as float32, then
    ``clip(y * 255 + 0.5, 0, 255)`` in float32 and truncated (gpu/descriptors.py's original steps)."""
    y = linear_to_srgb(x32).astype(np.float32)
    return np.clip(y * np.float32(255.0) + np.float32(0.5), 0, 255).astype(np.uint8)


def _srgb8_thresholds() -> np.ndarray:
    """For each code k = 1..255 the smallest float32 x whose ``_srgb8_reference`` is >= k.

    Every step of the reference is non-decreasing in x, so the code is a step function of x and
    counting the thresholds <= x reproduces it exactly; found by bisection over float32 bit patterns
    (ordered like the values for x >= 0), all 255 codes at once.
    """
    k = np.arange(1, 256, dtype=np.int64)
    lo = np.zeros(255, np.int64)  # bits of 0.0: code 0
    hi = np.full(255, np.float32(1.0).view(np.int32), np.int64)  # bits of 1.0: code 255
    while np.any(hi - lo > 1):
        mid = (lo + hi) // 2
        ok = _srgb8_reference(mid.astype(np.int32).view(np.float32)) >= k
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
    return hi.astype(np.int32).view(np.float32)


_SRGB8_TABLES = None
_ONE_BITS = int(np.float32(1.0).view(np.uint32))


def _srgb8_tables(shift: int = 16):
    """Bucket tables over float32 bit patterns: bucket b = bits >> shift holds at most one threshold,
    so code = base[b] + (x >= edge[b]) (edge = +inf where the code is constant in the bucket)."""
    thr = _srgb8_thresholds()
    bits = thr.view(np.uint32).astype(np.int64)
    buckets = _ONE_BITS >> shift
    if len(np.unique(bits >> shift)) != len(bits) or buckets >= 1 << 20:
        return _srgb8_tables(shift - 2)  # two thresholds share a bucket: finer buckets (never needed here)
    starts = (np.arange(buckets + 1, dtype=np.int64) << shift).astype(np.uint32).view(np.float32)
    base = np.searchsorted(thr, starts, side="right").astype(np.uint8)  # the code at each bucket's first value
    edge = np.full(buckets + 1, np.inf, np.float32)
    inside = (bits >> shift)
    moved = thr > starts[inside]  # a threshold at a bucket's very start is already in base
    edge[inside[moved]] = thr[moved]
    return shift, base, edge


def linear_to_srgb8(x) -> np.ndarray:
    """float32 linear values -> 8-bit sRGB codes, bit for bit ``_srgb8_reference`` (tested against it
    at every threshold) but two table look-ups per value instead of a float64 power (~10x faster)."""
    global _SRGB8_TABLES
    if _SRGB8_TABLES is None:
        _SRGB8_TABLES = _srgb8_tables()
    shift, base, edge = _SRGB8_TABLES
    xc = np.clip(np.asarray(x, np.float32), 0.0, 1.0) + np.float32(0.0)  # codes are flat outside [0, 1]; -0 -> +0
    b = np.minimum(xc.view(np.uint32) >> shift, len(base) - 1)  # (NaN would index past the tables)
    return base[b] + (xc >= edge[b])
