"""Geometric specular anti-aliasing (wgsl/common_specular_aa.wgsl, RenderSettings.specular_aa) measured against
the truth: a roughness-0.02 metal sphere under a point light, its highlight narrower than a pixel (alpha x the
sphere's radius in pixels ~ 0.4), against the 64-spp supersampled render of the unfiltered BRDF (the pixel's
box integral, bench/reference.py's jittered grid). The camera is shifted so the mirror point lies on a pixel
centre: without the filter that one sample hits the lobe's peak (a firefly); with it the pixel holds about the
lobe's pixel-integrated energy. Figures (lavapipe and GL llvmpipe alike; docs/rendering.md "Numerical guards"):
off: peak pixel 4.7-5.0 x the reference's, 3x3 energy 4.1-4.3 x, 8-bit error around the highlight 106/255;
on (raster and visibility paths): 0.88 x, 1.10-1.11 x, 33/255; the widened lobe's brighter tails: see
``test_specular_aa_tails``.
"""

import numpy as np
import pytest

from benzin.bench.reference import JitteredCamera, offsets
from benzin.scene import PointLight, Transform, uv_sphere

SIZE = (64, 64)
EYE = np.array([0.0, 0.0, 3.5])
LIGHT = np.array([1.5, 2.0, 3.0])
ROUGHNESS = 0.02
EV_PEAK = -18.65  # the reference's highlight pixel displays at ~0.5 (its radiance 2.06e5)


def mirror_point():
    """The unit sphere's point whose normal is the half vector of eye and light (float64 fixed point)."""
    n = np.array([0.0, 0.0, 1.0])
    for _ in range(200):
        h = (EYE - n) / np.linalg.norm(EYE - n) + (LIGHT - n) / np.linalg.norm(LIGHT - n)
        n = h / np.linalg.norm(h)
    return n


@pytest.fixture(scope="module")
def scene(ref):
    w = ref.world_of((uv_sphere(1.0, 128, 256), ref.material((0.9, 0.9, 0.9), 1.0, ROUGHNESS)))
    w.create_entity(Transform(translation=LIGHT), PointLight((1.0, 1.0, 1.0), 20.0))
    p = mirror_point()
    cam = ref.camera(tuple(EYE), tuple(p), yfov=np.radians(1.5))  # the sphere ~1000 px across
    c = np.asarray(cam.projection(1.0)) @ np.asarray(cam.view_from_world) @ np.append(p, 1.0)
    px = ((c[0] / c[3] + 1) / 2 * SIZE[0], (1 - c[1] / c[3]) / 2 * SIZE[1])
    centre = (np.floor(px[0]) + 0.5, np.floor(px[1]) + 0.5)
    cam = JitteredCamera(cam, centre[0] - px[0], centre[1] - px[1], SIZE)  # the mirror point on a pixel centre
    return w, cam, (int(centre[1]), int(centre[0]))


def shoot(ref, w, cam, spp=1, ev=EV_PEAK, **settings):
    """(HDR, 8-bit display) averaged over ``spp`` jittered samples (the reference's box filter)."""
    r = ref.renderer(SIZE, shadows="none", exposure=ev, **settings)
    hdr = ldr = 0.0
    for dx, dy in offsets(spp) if spp > 1 else [(0.0, 0.0)]:
        out = r.render(w, JitteredCamera(cam, dx, dy, SIZE), want_hdr=True)
        hdr = hdr + r.read_hdr()[..., :3].astype(np.float64)
        ldr = ldr + out.read()[..., :3].astype(np.float64)
    r.close()
    n = spp if spp > 1 else 1
    return hdr / n, ldr / n


def figures(img, truth, at):
    (h, l8), (rh, rl8) = img, truth
    y, x = at
    win = (slice(y - 1, y + 2), slice(x - 1, x + 2))
    halo = (slice(y - 6, y + 7), slice(x - 6, x + 7))
    return {"peak": h[win].max() / rh[win].max(), "energy": h[win].sum() / rh[win].sum(),
            "halo8": float(np.abs(l8[halo] - rl8[halo]).max()), "mean8": float(np.abs(l8 - rl8).mean())}


@pytest.fixture(scope="module")
def truth(ref, scene):
    w, cam, _ = scene
    return shoot(ref, w, cam, spp=64, specular_aa=False)


@pytest.mark.gpu
def test_specular_aa_against_the_supersampled_truth(ref, scene, truth):
    w, cam, at = scene
    assert np.unravel_index(truth[0][..., 0].argmax(), truth[0].shape[:2]) == at
    off = figures(shoot(ref, w, cam, specular_aa=False), truth, at)
    print(f"\noff: {off}")
    assert off["peak"] > 4.0 and off["energy"] > 3.5 and off["halo8"] > 80  # firefly: 4.7-5.0, 4.1-4.3, 106
    for geometry in ("raster", "visibility"):
        on = figures(shoot(ref, w, cam, specular_aa=True, geometry=geometry), truth, at)
        print(f"on, {geometry}: {on}")
        assert 0.75 <= on["peak"] <= 1.1, on  # measured 0.88
        assert 0.95 <= on["energy"] <= 1.25, on  # measured 1.10
        assert on["halo8"] <= 40, on  # measured 33 (a neighbour: the widened lobe's tail)


@pytest.mark.gpu
def test_specular_aa_tails(ref, scene):
    """The cost, measured: GGX widened in alpha^2 keeps GGX's heavy tails, so with the highlight 32 x
    overexposed (a sun glint) the pixels around it are brighter than the truth's; bounded at its measured
    figure, the unfiltered one's beside it (it only misses the firefly, which saturates either way)."""
    w, cam, at = scene
    truth = shoot(ref, w, cam, spp=64, ev=EV_PEAK + 5, specular_aa=False)
    off = figures(shoot(ref, w, cam, ev=EV_PEAK + 5, specular_aa=False), truth, at)
    on = figures(shoot(ref, w, cam, ev=EV_PEAK + 5, specular_aa=True), truth, at)
    print(f"\noverexposed x32: off {off}\non {on}")
    assert off["halo8"] <= 40 and on["halo8"] <= 125 and on["mean8"] <= 1.0, (off, on)  # 26, 107-109, 0.80


def test_bad_knob_values_are_refused():
    from benzin.errors import ConfigError
    from benzin.render.settings import RenderSettings

    with pytest.raises(ConfigError, match="specular_aa"):
        RenderSettings(specular_aa="yes").validated()
    with pytest.raises(ConfigError, match="DFG source 'lut'"):
        RenderSettings(dfg="lut").validated()
