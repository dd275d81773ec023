"""The full radiance range: pre-exposed HDR (gpu_structs.py Frame) against the float64 glTF BRDF.

The HDR target (rgba16float: 6e-5 .. 65504) holds radiance x 2^EV, with the exposure applied to the
lights' intensities before anything else, so what reaches it is the displayed value whatever the
scene's absolute brightness. A sphere under the sun and a point light with an emissive quad beside it:
  * intensity sweep 1e-8 .. 1e8 with the compensating exposure EV = -log2(k): every 8-bit pixel within 1
    level of the k = 1 image and within 2 levels of the float64 reference (tonemapped in float64);
    before, 1e-8 rendered black and 1e8 clipped at 65000;
  * EV from -126 to +126 with every tonemapper, intensities compensated: within 2 levels of the float64
    reference, so no pixel whose reference is > 0.5 turns black (ACES went black from +50 EV);
    uncompensated at +126 EV every lit pixel is white (light x 2^126 overflows float32 to Inf, which
    the HDR write clamps to 65000);
  * an environment (sky and image-based light) under the same sweep: within 1 level of k = 1.
"""

import numpy as np
import pytest

from benzin.color import linear_to_srgb
from benzin.render.api.tonemap_cpu import tonemap as tonemap_f64
from benzin.render.settings import Sun
from benzin.scene import Environment, PointLight, Transform, quad, uv_sphere

SIZE = (64, 64)
BASE = (0.8, 0.3, 0.2)
SUN_DIR = (-0.3, -1.0, -0.4)
LIGHT = np.array([1.4, 1.1, 2.0])
QUAD_AT = np.array([-1.15, 0.85, 0.3])
EMISSIVE = (1.0, 0.5, 0.2)


def scene(ref, k, sun_lux, point_cd, emissive=True):
    """The sphere, the point light (``point_cd`` x k) and the emissive quad (emission x k)."""
    items = [(uv_sphere(1.0, 128, 256), ref.material(BASE, 0.0, 0.5))]
    if emissive:
        glow = ref.material((0.0, 0.0, 0.0), 0.0, 1.0, emissive_factor=EMISSIVE, emissive_strength=k)
        items.append((quad(0.6, plane="xy"), glow, Transform(translation=QUAD_AT.copy())))
    w = ref.world_of(*items)
    w.create_entity(Transform(translation=LIGHT.copy()), PointLight((1.0, 0.9, 0.8), point_cd * k))
    return w, Sun(direction=SUN_DIR, color=(1.0, 1.0, 1.0), intensity=sun_lux * k)


def reference(ref, cam, sun_lux, point_cd, emissive=True):
    """Float64 radiance (at k = 1) of the sphere and the quad at every pixel, and the mask where it is valid."""
    origins, dirs = ref.camera_rays(cam, *SIZE)
    eye, rough = ref.eye_of(cam), float(ref.unorm8(0.5))
    p, n, hit = ref.ray_sphere(origins, dirs, np.zeros(3), 1.0)
    b = ref.srgb8_roundtrip(BASE)
    want = (ref.shade_sun(b, 0.0, rough, p, n, eye, SUN_DIR, (1, 1, 1), sun_lux)
            + ref.shade_point(b, 0.0, rough, p, n, eye, LIGHT, (1.0, 0.9, 0.8), point_cd))
    mask = ref.erode(hit & (-np.sum(n * dirs, -1) > 0.2), 2)
    t = (QUAD_AT[2] - origins[..., 2]) / dirs[..., 2]
    q = origins + t[..., None] * dirs
    on_quad = ref.erode(np.all(np.abs(q[..., :2] - QUAD_AT[:2]) < 0.3, -1), 1) & ~hit
    nq = np.broadcast_to(np.array([0.0, 0.0, 1.0]), q.shape)
    glow = (np.asarray(EMISSIVE) + ref.shade_sun(0.0, 0.0, 1.0, q, nq, eye, SUN_DIR, (1, 1, 1), sun_lux)
            + ref.shade_point(0.0, 0.0, 1.0, q, nq, eye, LIGHT, (1.0, 0.9, 0.8), point_cd))
    if not emissive:
        return want, mask
    want = np.where(on_quad[..., None], glow, want)
    return want, mask | on_quad


def display8(radiance, op):
    return np.round(linear_to_srgb(tonemap_f64(radiance, 0.0, op)) * 255).astype(int)


def render8(r, world, cam, sun, ev, op="neutral", **kw):
    """The 8-bit image of ``world`` through renderer ``r`` with these settings (one renderer per test)."""
    r.settings = r.settings.copy(tonemap=op, exposure=ev, sun=sun, **kw)
    return r.render(world, cam).read()[..., :3].astype(int)


@pytest.mark.gpu
def test_intensity_sweep_with_compensating_exposure(ref):
    cam = ref.camera((0.0, 0.35, 3.5), (0.0, 0.0, 0.0))
    r = ref.renderer(SIZE, lighting="compute", shadows="none")  # the float64 reference is unshadowed
    want, mask = reference(ref, cam, 3.0, 6.0)
    want8 = display8(want, "neutral")
    images = {}
    for k in (1e-8, 1e-4, 1.0, 1e4, 1e8):
        world, sun = scene(ref, k, 3.0, 6.0)
        images[k] = render8(r, world, cam, sun, -np.log2(k))
    assert mask.sum() > 1000 and want8[mask].max() > 200
    for k, img in images.items():
        same = int(np.abs(img - images[1.0]).max())
        truth = int(np.abs(img[mask] - want8[mask]).max())
        print(f"\nintensity x {k:g} at {-np.log2(k):+.2f} EV: max {same} levels from x 1, {truth} from float64")
        assert same <= 1, f"x {k:g}: {same} levels from the x 1 image"
        assert truth <= 2, f"x {k:g}: {truth} levels from the float64 reference"


@pytest.mark.gpu
@pytest.mark.parametrize("op", ["none", "reinhard", "aces", "neutral"])
def test_extreme_exposure(ref, op):
    """Lights (2 lux, 2 cd: 2^126 x 2 still fits a float32) at EV +-126; the emissive quad to +-120 EV
    (its emission x 2^-126 would be a float32 subnormal: emission and intensities are float32 values)."""
    cam = ref.camera((0.0, 0.35, 3.5), (0.0, 0.0, 0.0))
    r = ref.renderer(SIZE, lighting="compute")
    for ev in (-126.0, -120.0, -64.0, -16.0, 16.0, 64.0, 120.0, 126.0):
        glow = abs(ev) <= 120
        want, mask = reference(ref, cam, 2.0, 2.0, emissive=glow)
        want8 = display8(want, op)
        bright = mask & (want8.max(-1) > 127)  # the reference pixel (8-bit sRGB) is > 0.5
        world, sun = scene(ref, 2.0 ** -ev, 2.0, 2.0, emissive=glow)
        img = render8(r, world, cam, sun, ev, op)
        err = int(np.abs(img[mask] - want8[mask]).max())
        black = int((img[bright].max(-1) == 0).sum())
        print(f"\n{op} at {ev:+g} EV (intensities x 2^{-ev:+g}): max {err} levels from float64, "
              f"{black} of {bright.sum()} reference-bright pixels black")
        assert bright.sum() > 100
        assert black == 0 and err <= 2, f"{op} at {ev:+g} EV: {err} levels off, {black} reference-bright px black"
    world, sun = scene(ref, 1.0, 2.0, 2.0)
    img = render8(r, world, cam, sun, 126.0, op)
    want, mask = reference(ref, cam, 2.0, 2.0)
    lit = mask & (want.max(-1) > 1e-3)
    print(f"{op} at +126 EV, uncompensated: lit pixels min {img[lit].max(-1).min()}")
    assert img[lit].max(-1).min() >= 250, f"{op}: a lit pixel is not white at +126 EV"


@pytest.mark.gpu
def test_environment_under_exposure(ref):
    """Sky and image-based light with environment intensity x k and EV = -log2(k): the same 8-bit image."""
    cam = ref.camera((0.0, 0.35, 3.5), (0.0, 0.0, 0.0))
    r = ref.renderer(SIZE, lighting="compute")
    sky = np.ones((16, 32, 3), np.float32) * np.linspace(2.0, 0.1, 16, dtype=np.float32)[:, None, None]
    images = {}
    for k in (1e-8, 1.0, 1e8):
        world = ref.world_of((uv_sphere(1.0, 64, 128), ref.material(BASE, 0.0, 0.5)))
        world.create_entity(Environment(sky))
        images[k] = render8(r, world, cam, Sun(intensity=0.0), -np.log2(k), env_intensity=k)
    assert images[1.0].std() > 10
    for k in (1e-8, 1e8):
        d = int(np.abs(images[k] - images[1.0]).max())
        print(f"\nenvironment x {k:g}: max {d} levels from x 1")
        assert d <= 1
