"""The antialias benchmark's references and its suite entry (benzin/bench/antialias.py)."""

import json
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
    """64 jittered sub-images through FilteredAccumulator = the resolve filter applied to the 8x8-supersampled
    image they come from (1e-12), the border included."""
    from benzin.bench.antialias import FilteredAccumulator

    s = 8
    s8 = np.random.default_rng(3).random((5 * s, 7 * s, 3))
    acc = FilteredAccumulator(1.0)
    offsets = (np.arange(s) + 0.5) / s - 0.5
    for ky, oy in enumerate(offsets):
        for kx, ox in enumerate(offsets):
            acc.add(s8[ky::s, kx::s], ox, oy)
    np.testing.assert_allclose(acc.value(), direct_filter(s8, s, 1.0), atol=1e-12)


@pytest.mark.gpu
def test_antialias_knob_report(tmp_path):
    """One tiny run: every mode gets a time and errors against the 64-spp reference; SSAA beats none on the
    edge pixels (a test of the suite's plumbing, not of lavapipe's speed)."""
    from benzin.cli import main

    rc = main(["bench", "--scene", "knobs", "--knobs", "antialias", "--size", "48x27", "--frames", "2", "--warmup",
               "1", "--lights", "2", "--assets", "bundled", "--budget", "2", "--no-plots", "--quiet",
               "--out", str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert list(res["knobs"]) == ["antialias"]
    rows = {r["value"]: r for r in res["knobs"]["antialias"]["rows"]}
    assert list(rows) == ["none", "fxaa", "ssaa4", "ssaa16"]
    for r in rows.values():
        assert "error" not in r and r["gpu_median_ms"] > 0 and r["errors"]["edge_pixels"] > 0
    assert rows["ssaa4"]["errors"]["edge_ldr_psnr_db"] > rows["none"]["errors"]["edge_ldr_psnr_db"] + 3
    assert "aa.resolve" in rows["ssaa4"]["gpu_pass_ms"] and "fxaa" in rows["fxaa"]["gpu_pass_ms"]
    assert "### antialias" in (tmp_path / "results.md").read_text()
