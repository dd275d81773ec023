"""Anti-aliasing against an analytic half-plane edge (benzin/render/passes/antialias.py).

The scene: an unlit white quad (HDR exactly 1) over a black background seen by an orthographic camera of
one world unit per pixel, its straight edge at 20 degrees through the image. Each pixel's exact coverage
is the area of the half-plane clipped to the pixel's square (Sutherland-Hodgman, shoelace: float64).

- The SSAA resolve equals, to fp16 precision (2e-3), the normalised Blackman-Harris-weighted mean of the
  sub-pixel samples' coverage (a sample is covered when its centre is inside the half-plane): the filter.
- Against the exact coverage, the mean error over the edge pixels (0 < coverage < 1) falls from the
  one-sample render's (0.195 measured: each pixel is 0 or 1) to below 0.07 with ssaa4 and 0.025 with
  ssaa16 (measured on lavapipe: 0.050 and 0.015; a 2x2 / 4x4 box of the same samples: 0.060 and 0.017),
  and no pixel more than 2 pixels off the edge changes.
- FXAA, on the tonemapped image (decoded to linear): the edge pixels' mean error drops below 0.8x the
  one-sample render's (measured 0.133 against 0.195), and pixels further than 2 pixels from the edge are
  bit-identical to it.
- With antialias "none" nothing extra is built; debug views keep one sample per pixel.
"""

import numpy as np
import pytest

from benzin.color import srgb_to_linear
from benzin.scene import OrthographicCamera, Transform, quad

W, H = 40, 28
ANGLE = np.radians(20.0)
NORMAL = np.array([np.cos(ANGLE), np.sin(ANGLE)])  # covered: NORMAL . (x, y) < OFFSET (world = pixel units)
OFFSET = 1.37


def clip_area(x0, y0, x1, y1, n, c) -> float:
    """Area of the rectangle [x0, x1] x [y0, y1] inside the half-plane n . p < c (float64, exact)."""
    poly = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    out = []
    for i, p in enumerate(poly):
        q = poly[(i + 1) % len(poly)]
        dp, dq = n @ np.array(p) - c, n @ np.array(q) - c
        if dp <= 0:
            out.append(p)
        if (dp < 0) != (dq < 0) and dp != dq:
            t = dp / (dp - dq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    if len(out) < 3:
        return 0.0
    xs, ys = np.array(out).T
    return 0.5 * abs(float(xs @ np.roll(ys, -1) - ys @ np.roll(xs, -1)))


def pixel_rect(i, j):
    """World rectangle of pixel (row j, column i): x right, y up, row 0 at the top."""
    x0, y1 = -W / 2 + i, H / 2 - j
    return x0, y1 - 1, x0 + 1, y1


@pytest.fixture(scope="module")
def coverage():
    return np.array([[clip_area(*pixel_rect(i, j), NORMAL, OFFSET) for i in range(W)] for j in range(H)])


def sample_coverage(s):
    """(H*s, W*s) 0/1: is each sub-pixel sample centre inside the half-plane."""
    x = -W / 2 + (np.arange(W * s) + 0.5) / s
    y = H / 2 - (np.arange(H * s) + 0.5) / s
    xx, yy = np.meshgrid(x, y)
    return (NORMAL[0] * xx + NORMAL[1] * yy < OFFSET).astype(np.float64)


def blackman_harris(d, radius=1.0):
    t = np.clip(0.5 + 0.5 * d / radius, 0.0, 1.0)
    return (0.35875 - 0.48829 * np.cos(2 * np.pi * t) + 0.14128 * np.cos(4 * np.pi * t)
            - 0.01168 * np.cos(6 * np.pi * t)) * (np.abs(d) < radius)


def resolve_reference(samples, s, radius=1.0):
    """The resolve in float64: per output pixel, the normalised separable window over the samples."""
    centres = (np.arange(W * s) + 0.5) / s  # sample centres in output pixels
    wx = blackman_harris(centres[None, :] - (np.arange(W) + 0.5)[:, None], radius)  # (W, W*s)
    centres = (np.arange(H * s) + 0.5) / s
    wy = blackman_harris(centres[None, :] - (np.arange(H) + 0.5)[:, None], radius)  # (H, H*s)
    return (wy @ samples @ wx.T) / (wy.sum(1)[:, None] * wx.sum(1)[None, :])


def edge_scene(ref):
    rot = (0.0, 0.0, np.sin(ANGLE / 2), np.cos(ANGLE / 2))  # the quad's +X edge turned onto NORMAL
    half = 200.0
    t = (OFFSET - half) * np.array([*NORMAL, 0.0])
    world = ref.world_of((quad(2 * half, plane="xy"), ref.material((1.0, 1.0, 1.0), unlit=True),
                          Transform(translation=tuple(t), rotation=rot)))
    cam = OrthographicCamera(W / 2, H / 2, 0.0, 10.0)
    cam.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0))
    return world, cam


@pytest.fixture(scope="module")
def renders(ref):
    """antialias mode -> (HDR red channel, 8-bit output decoded to linear red, renderer's live passes)."""
    world, cam = edge_scene(ref)
    out = {}
    with pytest.MonkeyPatch.context() as mp:  # the compute tonemap and FXAA (GPUs' offscreen default) on every adapter
        mp.setattr("benzin.render.renderer.default_compute_tonemap", lambda device: True)
        r = ref.renderer((W, H), keep_gbuffer=False)
        for mode in ("none", "fxaa", "ssaa4", "ssaa16"):
            r.settings.antialias = mode
            tex = r.render(world, cam, want_hdr=True)
            ldr = srgb_to_linear(tex.read()[..., 0].astype(np.float64) / 255.0)
            out[mode] = (r.read_hdr()[..., 0].astype(np.float64), ldr, list(r.plan.live_passes))
            if mode == "fxaa":
                assert "FXAA_CS" in r.plan.permutations["fxaa"][0].defines
    # the fragment variants: tonemap and FXAA as fullscreen draws, FXAA decoding into an sRGB target
    r = ref.renderer((W, H), keep_gbuffer=False, antialias="fxaa", lighting="fragment")
    tex = r.render(world, cam)
    assert tex.format.endswith("-srgb") and "DECODE_SRGB" in r.plan.permutations["fxaa"][0].defines
    out["fxaa fragment"] = (None, srgb_to_linear(tex.read()[..., 0].astype(np.float64) / 255.0), [])
    return out


def edge_band(coverage, n=0):
    band = (coverage > 0) & (coverage < 1)
    for _ in range(n):
        band = band | np.roll(band, 1, 0) | np.roll(band, -1, 0) | np.roll(band, 1, 1) | np.roll(band, -1, 1)
    return band


@pytest.mark.gpu
def test_one_sample_render_is_the_centre_sample(renders):
    """Sanity of the scene itself: without AA each pixel is its centre's coverage (0 or 1)."""
    np.testing.assert_array_equal(renders["none"][0], sample_coverage(1))
    assert "aa.resolve" not in renders["none"][2] and "fxaa" not in renders["none"][2]


@pytest.mark.gpu
@pytest.mark.parametrize("mode, s", [("ssaa4", 2), ("ssaa16", 4)])
def test_ssaa_resolve_is_the_filter(renders, mode, s):
    hdr, _, live = renders[mode]
    assert "aa.resolve" in live
    np.testing.assert_allclose(hdr, resolve_reference(sample_coverage(s), s), atol=2e-3)


@pytest.mark.gpu
@pytest.mark.parametrize("mode, tol", [("ssaa4", 0.07), ("ssaa16", 0.025)])
def test_ssaa_against_exact_coverage(renders, coverage, mode, tol):
    band = edge_band(coverage)
    err_none = np.abs(renders["none"][0] - coverage)[band].mean()
    err = np.abs(renders[mode][0] - coverage)[band].mean()
    assert err_none > 0.15 and err < tol, (err_none, err)
    far = ~edge_band(coverage, 2)
    np.testing.assert_array_equal(renders[mode][0][far], renders["none"][0][far])


@pytest.mark.gpu
def test_fxaa_against_exact_coverage(renders, coverage):
    hdr, ldr, live = renders["fxaa"]
    assert "fxaa" in live and "aa.resolve" not in live
    np.testing.assert_array_equal(hdr, renders["none"][0])  # FXAA works after the tonemap: HDR untouched
    band = edge_band(coverage)
    err_none = np.abs(renders["none"][1] - coverage)[band].mean()
    err = np.abs(ldr - coverage)[band].mean()
    assert err < 0.8 * err_none, (err_none, err)
    far = ~edge_band(coverage, 2)
    np.testing.assert_array_equal(ldr[far], renders["none"][1][far])
    # the fragment variant (sRGB target: decoded, encoded again on write) gives the compute one's bytes +-1
    np.testing.assert_allclose(renders["fxaa fragment"][1], ldr, atol=0.01)


@pytest.mark.gpu
def test_debug_views_stay_one_sample(ref):
    world, cam = edge_scene(ref)
    r = ref.renderer((W, H), keep_gbuffer=False, antialias="ssaa16", view="albedo")
    r.render(world, cam)
    assert r.internal_size == (W, H) and "aa.resolve" not in r.plan.live_passes


@pytest.mark.gpu
def test_api_argument(ref, renders):
    """render_to_array(..., antialias=) gives the renderer's SSAA image; a bad mode is one ConfigError."""
    from benzin.errors import ConfigError
    from benzin.render.api.render import render_to_array
    from benzin.render.settings import RenderSettings

    world, cam = edge_scene(ref)
    base = RenderSettings(tonemap="none", ambient=0.0)
    # lighting "none": the scene as built (the API's default preset would add the sky and a key light)
    hdr = render_to_array(world, cam, (W, H), settings=base, output="hdr", antialias="ssaa4", lighting="none")
    np.testing.assert_array_equal(hdr[..., 0], renders["ssaa4"][0])
    with pytest.raises(ConfigError, match="antialias mode 'msaa'"):
        render_to_array(world, cam, (W, H), settings=base, antialias="msaa")
