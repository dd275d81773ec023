"""The antialias benchmark's references and its suite entry (benzin/bench/antialias.py)."""

import os

import numpy as np
import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)


def direct_filter(s8, s, radius):
    """Blackman-Harris resolve of an s x s supersampled image in float64, written out directly."""
    from benzin.bench.antialias import blackman_harris

    h, w = s8.shape[0] // s, s8.shape[1] // s
    wx = blackman_harris((np.arange(w * s) + 0.5)[None, :] / s - (np.arange(w) + 0.5)[:, None], radius)
    wy = blackman_harris((np.arange(h * s) + 0.5)[None, :] / s - (np.arange(h) + 0.5)[:, None], radius)
    return np.einsum("ya,abc,xb->yxc", wy, s8, wx) / (wy.sum(1)[:, None, None] * wx.sum(1)[None, :, None])


def test_filtered_reference_equals_the_direct_filter():
    """The reference's separable Blackman-Harris resolve of an 8x8-supersampled image = the filter written out
    directly (1e-12), the border included; with box weights, the mean of each pixel's samples."""
    from benzin.bench.antialias import blackman_harris, resolve_grid

    s = 8
    s8 = np.random.default_rng(3).random((5 * s, 7 * s, 3))
    offsets = (np.arange(s) + 0.5) / s - 0.5
    got = resolve_grid(s8, s, lambda d: blackman_harris(d + offsets, 1.0))
    np.testing.assert_allclose(got, direct_filter(s8, s, 1.0), atol=1e-12)
    box = resolve_grid(s8, s, lambda d: np.full(s, float(d == 0)))
    np.testing.assert_allclose(box, s8.reshape(5, s, 7, s, 3).mean(axis=(1, 3)), atol=1e-12)


def test_errors_and_table():
    """aa_errors on a synthetic reference: an image off by 4/255 on the edge pixels only has inf PSNR
    elsewhere, edge mean abs 4 and edge PSNR 20 log10(255 / 4); the markdown table shows the rows."""
    from benzin.bench.antialias import aa_errors
    from benzin.bench.report import antialias_table

    rng = np.random.default_rng(5)
    hdr = rng.random((6, 8, 3))
    ldr = np.round(rng.random((6, 8, 3)) * 200)
    edges = np.zeros((6, 8), bool)
    edges[2, 1:5] = True
    ref = {"hdr": hdr, "ldr": ldr, "edges": edges, "hdr_bh": hdr, "ldr_bh": ldr}
    img = ldr.copy()
    img[edges] += 4
    e = aa_errors(ref, hdr, img.astype(np.uint8))
    assert e["hdr_psnr_db"] is None and e["edge_pixels"] == 4 and e["edge_ldr_mean_abs"] == 4.0
    assert e["edge_ldr_psnr_db"] == pytest.approx(20 * np.log10(255 / 4), abs=1e-3)
    assert e["ldr_psnr_db"] == pytest.approx(e["edge_ldr_psnr_db"] + 10 * np.log10(48 / 4), abs=1e-3)
    row = {"value": "ssaa4", "gpu_median_ms": 1.5, "gpu_p95_ms": 1.7, "errors": e, "peak_bytes": 2**20,
           "gpu_pass_ms": {"aa.resolve": 0.25}}
    md = antialias_table({"reference": "64 spp", "edge_spread": 8, "rows": [row]})
    assert "### antialias" in md and "| ssaa4 | 1.500 | 1.700 |" in md and "0.250" in md
