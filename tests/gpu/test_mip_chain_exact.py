"""Texture mips made faster stay bit for bit what they were: ``color.linear_to_srgb8`` against the float64
encode it replaces (at every code threshold and around it), and whole mip chains against the
original float64 steps. No GPU needed."""

import numpy as np

from benzin import color
from benzin.gpu import mips


def test_srgb8_tables_reproduce_the_float64_encode_at_every_threshold():
    thr = color._srgb8_thresholds()
    assert len(thr) == 255 and np.all(np.diff(thr) > 0)
    below, above = np.nextafter(thr, np.float32(-1)), np.nextafter(thr, np.float32(2))
    x = np.concatenate([thr, below, above, np.float32([0.0, -0.0, 1e-30, 1.0, 1.5, -2.0])]).astype(np.float32)
    assert np.array_equal(color.linear_to_srgb8(x), color._srgb8_reference(x))
    codes = color.linear_to_srgb8(thr)
    assert np.array_equal(codes, np.arange(1, 256)) and np.array_equal(color.linear_to_srgb8(below), codes - 1)


def test_srgb8_on_a_million_random_values():
    x = np.random.default_rng(7).random(1_000_000, dtype=np.float32) ** 3  # dense near 0, like linear colour
    assert np.array_equal(color.linear_to_srgb8(x), color._srgb8_reference(x))


def _reference_chain(level0, srgb):
    """The original mip steps: float32 linear, 2x2 box, float64 sRGB encode, float32 quantise."""
    lin = color.SRGB8_TO_LINEAR[level0] if srgb else level0.astype(np.float32) * (1.0 / 255.0)
    if srgb:
        lin[..., 3] = level0[..., 3] * (1.0 / 255.0)
    out = []
    for _ in range(1, mips.mip_count(*level0.shape[1::-1])):
        lin = mips._box2x2(lin)
        enc = lin.copy()
        if srgb:
            enc[..., :3] = color.linear_to_srgb(enc[..., :3])
        out.append(np.clip(enc * 255.0 + 0.5, 0, 255).astype(np.uint8))
    return out


def test_mip_chains_are_unchanged():
    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, (64, 32, 4), dtype=np.uint8)
    for fmt, srgb in (("rgba8unorm-srgb", True), ("rgba8unorm", False)):
        got, want = mips.mip_levels(img, fmt), _reference_chain(img, srgb)
        assert len(got) == len(want) == 6
        for level, (g, w) in enumerate(zip(got, want), start=1):
            assert np.array_equal(g, w), f"{fmt} mip {level}"
