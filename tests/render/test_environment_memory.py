"""Environments in bounded memory (issue 11 item 4): the source is streamed in strips, projected onto
SH at full resolution in float64 and box-filtered down to at most EQUIRECT_MAX_WIDTH. An 8k HDRI
needed > 7 GB (float64 (H, W, 9) SH arrays, several full-size copies); 16k x 8k did not fit in 3 GB.
"""

import tracemalloc

import numpy as np
import pytest

from benzin.render.environment.hdr import decode_rgbe, encode_rgbe_file
from benzin.render.environment.prepare import prepare_equirect
from benzin.render.environment.sh import (
    SH_BANDS, SH_COSINE_KERNEL, equirect_directions, equirect_solid_angles, sh_basis,
)


def reference_sh(img):
    """E/pi coefficients by the textbook sum over every texel, float64 (env_sh conventions)."""
    h, w = img.shape[:2]
    weight = np.broadcast_to(equirect_solid_angles(h, w), (h, w))
    basis = sh_basis(equirect_directions(h, w)) * weight[..., None]
    radiance = basis.reshape(-1, 9).T @ img.reshape(-1, 3).astype(np.float64)
    return radiance * (SH_COSINE_KERNEL[SH_BANDS] / np.pi)[:, None]


def box(img, k):
    h, w = img.shape[:2]
    return img.reshape(h // k, k, w // k, k, 3).mean(axis=(1, 3))


def test_streamed_file_matches_the_whole_image(tmp_path):
    """A +Y / -X (flipped) Radiance file, streamed and filtered 4x, against its full decode."""
    rng = np.random.default_rng(3)
    img = (rng.random((64, 128, 3)) * np.linspace(0.1, 40.0, 128)[None, :, None]).astype(np.float32)
    data = encode_rgbe_file(img).replace(b"-Y 64 +X 128", b"+Y 64 -X 128")
    p = tmp_path / "flipped.hdr"
    p.write_bytes(data)
    full = decode_rgbe(data)
    got = prepare_equirect(p, max_width=32)
    assert got.source_shape == (64, 128, 3) and got.image.shape == (16, 32, 3)
    np.testing.assert_allclose(got.image, box(full, 4), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(got.sh, reference_sh(full), rtol=1e-9, atol=1e-12)


def test_large_source_needs_a_strip_not_a_copy():
    """A 4096 x 2048 float32 source (96 MiB) is prepared with far less than one copy of it. The
    environment L(d) = 1.5 + a d.y has known coefficients: E/pi = L_lm A_l / pi with
    L_00 = 1.5 sqrt(4 pi) (so 1.5 * 0.282095 * 4 pi), L_1-1 = a * 0.488603 * 4 pi / 3, the rest 0."""
    h, w = 2048, 4096
    a = np.array([1.0, 0.5, -0.25])
    y = equirect_directions(h, 1)[:, 0, 1]  # d.y at each row's centre
    src = np.empty((h, w, 3), np.float32)
    src[...] = (1.5 + y[:, None, None] * a).astype(np.float32)
    tracemalloc.start()
    try:
        got = prepare_equirect(src, max_width=1024)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert got.image.shape == (512, 1024, 3)
    assert peak < 40 << 20, f"peak {peak / 2**20:.0f} MiB for a 96 MiB source"
    want = np.zeros((9, 3))
    want[0] = 1.5 * 0.282095 * 4 * np.pi
    want[1] = a * 0.488603 * 4 * np.pi / 3 * (2 / 3)
    np.testing.assert_allclose(got.sh, want, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(got.image, box(src, 4), rtol=1e-5)


@pytest.mark.parametrize("bad", ["nan", "neg"])
def test_sanitising_warns_once_per_source(bad):
    a = np.ones((64, 128, 3), np.float32)
    a[::3, ::5, 1] = np.nan if bad == "nan" else -2.0
    with pytest.warns(UserWarning) as rec:
        got = prepare_equirect(a, max_width=32)
    assert len(rec) == 1 and np.isfinite(got.image).all() and got.image.min() >= 0
