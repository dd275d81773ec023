"""Texture resizing to power-of-two sides (materials.prepare_image) happens on linear values.

glTF 2.0 (3.9.2): base colour and emissive textures are sRGB-encoded, so averaging their encoded
values darkens every mix (Khronos' TextureLinearInterpolationTest). References are float64 numpy.
"""

import numpy as np

from benzin.render.extraction.texture_levels import prepare_image
from benzin.color import srgb_to_linear


def _linear(img):
    return srgb_to_linear(img[..., :3] / 255.0)


def test_two_texels_keep_their_linear_midpoint():
    """A 2x1 sRGB texture (black, green) grows to 4x4; the bilinear midpoint u = 0.5 (texels 1 and 2)
    is 0.5 linear within 8-bit steps (0.004), as sampling the 2x1 original on a GPU gives."""
    img = np.array([[[0, 0, 0, 255], [0, 255, 0, 255]]], np.uint8)
    out = prepare_image(img, 2048, srgb=True)
    assert out.shape == (4, 4, 4)
    mid = _linear(out)[:, 1:3, 1].mean()
    assert abs(mid - 0.5) <= 0.004, mid
    assert np.all(out[..., 3] == 255)


def test_resized_checkerboard_keeps_its_linear_mean():
    """A 96x96 checkerboard of 1-texel black/white squares (sRGB) becomes 128x128: its mean stays 0.5
    linear within 0.005 (encoded-value resampling gives 0.21)."""
    c = ((np.arange(96)[:, None] + np.arange(96)[None, :]) % 2 * 255).astype(np.uint8)
    img = np.dstack([c, c, c, np.full_like(c, 255)])
    out = prepare_image(img, 2048, srgb=True)
    assert out.shape == (128, 128, 4)
    mean = _linear(out).mean()
    assert abs(mean - 0.5) <= 0.005, mean


def test_linear_data_is_resampled_as_is():
    """Non-colour data (normal, metallic-roughness maps) is resampled without any transfer function:
    a linear ramp 0..255 over 6 texels stays a ramp (bilinear growth to 8: within 1/255 of the
    interpolated ramp), and shrinking 3000 -> 2048 keeps the mean within 0.5/255."""
    ramp = np.repeat(np.repeat(np.linspace(0, 255, 6)[None, :, None], 4, 2), 4, 0).astype(np.uint8)
    out = prepare_image(ramp, 2048, srgb=False)
    x = np.clip((np.arange(8) + 0.5) * 6 / 8 - 0.5, 0, 5)  # the new texel centres in old texel units
    want = np.interp(x, np.arange(6), ramp[0, :, 0].astype(np.float64))
    assert np.abs(out[0, :, 0] - want).max() <= 1.0
    rng = np.random.default_rng(1)
    big = rng.integers(0, 256, (8, 3000, 4), dtype=np.uint8)
    small = prepare_image(big, 2048, srgb=False)
    assert small.shape == (8, 2048, 4)
    assert abs(small.astype(np.float64).mean() - big.astype(np.float64).mean()) <= 0.5
