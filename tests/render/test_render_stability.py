"""Numerical stability: no NaN/Inf (and nothing above half-float max 65504, nothing negative) anywhere
in the HDR buffer for extreme materials, views, lights, meshes and scales; where an analytic answer
exists the error against the float64 glTF BRDF (conftest) is measured and bounded too.
"""

import numpy as np
import pytest

from benzin.render.settings import Sun
from benzin.scene import Environment, PointLight, Transform, quad, uv_sphere
from benzin.scene.model import Primitive

SUN = Sun(direction=(-0.3, -1.0, -0.4), color=(1.0, 1.0, 1.0), intensity=3.0)
MODES = ["compute", "fragment"]


def sky():
    return np.ones((16, 32, 3), np.float32) * np.linspace(2.0, 0.1, 16, dtype=np.float32)[:, None, None]


def render(ref, world, cam, mode="compute", size=(64, 64), **kw):
    r = ref.renderer(size, lighting=mode, sun=kw.pop("sun", SUN), **kw)
    r.render(world, cam, want_hdr=True)
    depth = ref.read_depth(r) if ref.depth_readable(r.device) else None  # None on GL (no depth copies)
    return r, r.read_hdr()[..., :3].astype(np.float64), depth


def need_depth(ref, depth):
    if depth is None:
        ref.read_depth(None)


def sphere_error(ref, hdr, depth, cam, center, radius, base, metallic, rough):
    """Max display-sense error (1/255 units) of a sun-lit sphere against numpy, silhouettes masked."""
    eye = ref.eye_of(cam)
    p = ref.world_from_depth(depth, cam)
    cov = depth > 0
    pn = np.where(cov[..., None], p, center + radius)
    n = (pn - center) / np.linalg.norm(pn - center, axis=-1, keepdims=True)
    v = (eye - pn) / np.linalg.norm(eye - pn, axis=-1, keepdims=True)
    mask = ref.erode(cov & (np.sum(n * v, -1) > 0.2), 2)
    want = ref.shade_sun(ref.srgb8_roundtrip(base), float(ref.unorm8(metallic)), float(ref.unorm8(rough)), pn, n, eye,
                         SUN.direction, SUN.color, SUN.intensity)
    assert mask.sum() > 200
    return float(np.abs(np.clip(hdr[mask], 0, 1) - np.clip(want[mask], 0, 1)).max() * 255)


@pytest.mark.gpu
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("rough", [0.0, 1.0])
@pytest.mark.parametrize("metallic", [0.0, 1.0])
def test_extreme_materials_finite(ref, mode, rough, metallic):
    """Roughness 0/1 x metalness 0/1 under sun + point light + environment: finite HDR; the sun-only
    render matches numpy within 2/255 (display sense) on every pixel, the roughness-0 mirror's
    highlight direction included (its delta lobe gives the punctual sun nothing, as in the reference
    renderer; a floor on alpha used to light the whole sphere with the GGX tail)."""
    base = (0.9, 0.6, 0.3)
    w = ref.world_of((uv_sphere(1.0, 64, 128), ref.material(base, metallic, rough)))
    w.create_entity(Transform(translation=np.array([0.8, 0.9, 1.6])), PointLight((1, 1, 1), 20.0))
    w.create_entity(Environment(sky()))
    cam = ref.camera((0, 0.3, 3.5), (0, 0, 0))
    _, hdr, _ = render(ref, w, cam, mode, ambient=0.03)
    ref.assert_finite_hdr(hdr, f"m={metallic} r={rough}")
    w = ref.world_of((uv_sphere(1.0, 128, 256), ref.material(base, metallic, rough)))
    _, hdr, depth = render(ref, w, cam, mode, size=(96, 96))
    ref.assert_finite_hdr(hdr)
    need_depth(ref, depth)
    err = sphere_error(ref, hdr, depth, cam, np.zeros(3), 1.0, np.asarray(base), metallic, rough)
    print(f"\n{mode} metallic={metallic} roughness={rough}: sun-only max error {err:.2f}/255")
    assert err <= 2.0


@pytest.mark.gpu
@pytest.mark.parametrize("mode", MODES)
def test_grazing_view_roughness_0(ref, mode):
    """Camera 1e-3 above a plane looking along it (N.V down to ~1e-4 near the horizon), roughness 0,
    sun from the front: finite everywhere; against numpy at the reconstructed positions (normal +Y)
    the error is measured on pixels with N.V > 0.01 and bounded by 4/255 x max(1, ref)."""
    w = ref.world_of((quad(400.0, plane="xz"), ref.material((0.7, 0.7, 0.7), 0.0, 0.0)))
    cam = ref.camera((0.0, 1e-3, 0.0), (0.0, 1e-3, -1.0), znear=1e-4)
    sun = Sun(direction=(0.0, -0.5, 1.0), color=(1, 1, 1), intensity=3.0)
    _, hdr, depth = render(ref, w, cam, mode, size=(96, 64), sun=sun)
    ref.assert_finite_hdr(hdr, "grazing")
    need_depth(ref, depth)
    eye = ref.eye_of(cam)
    p = ref.world_from_depth(depth, cam)
    cov = depth > 0
    pn = np.where(cov[..., None], p, np.array([0.0, 0.0, -1.0]))
    n = np.broadcast_to(np.array([0.0, 1.0, 0.0]), pn.shape)
    v = (eye - pn) / np.linalg.norm(eye - pn, axis=-1, keepdims=True)
    mask = ref.erode(cov, 1) & (v[..., 1] > 0.01)
    want = ref.shade_sun(ref.srgb8_roundtrip((0.7, 0.7, 0.7)), 0.0, 0.0, pn, n, eye, sun.direction, sun.color,
                         sun.intensity)
    rel = np.abs(hdr[mask] - want[mask]) / np.maximum(1.0, want[mask])
    print(f"\ngrazing {mode}: {mask.sum()} px, max error "
          f"{rel.max() * 255:.2f}/255 x max(1, ref), mean {rel.mean() * 255:.3f}")
    assert mask.sum() > 300
    assert rel.max() <= 4 / 255


@pytest.mark.gpu
@pytest.mark.parametrize("mode", MODES)
def test_lights_on_surface_and_overflow(ref, mode):
    """A point light exactly on the floor (d = 0 at one point), a 1e9 cd light, and both with range:
    HDR finite and <= 65504 (the shader clamps to 65000 instead of overflowing rgba16float)."""
    w = ref.world_of((quad(10.0, plane="xz"), ref.material((0.8, 0.8, 0.8), 0.0, 0.3)),
                     (uv_sphere(0.5, 16, 32), ref.material((0.8, 0.2, 0.2), 1.0, 0.0),
                      Transform(translation=np.array([1.0, 0.5, 0.0]))))
    w.create_entity(Transform(translation=np.array([0.0, 0.0, 0.0])), PointLight((1, 1, 1), 5.0))
    w.create_entity(Transform(translation=np.array([-1.0, 0.0, 0.5])), PointLight((1, 1, 1), 5.0, 2.0))
    w.create_entity(Transform(translation=np.array([0.0, 2.0, 1.0])), PointLight((1, 0.5, 0.2), 1e9))
    cam = ref.camera((0.0, 2.0, 4.0), (0, 0, 0))
    _, hdr, _ = render(ref, w, cam, mode, sun=Sun(intensity=1e9))
    ref.assert_finite_hdr(hdr, "overflow")
    assert hdr.max() >= 60000, "1e9 cd must saturate at the clamp, not vanish"


@pytest.mark.gpu
@pytest.mark.parametrize("mode", MODES)
def test_degenerate_mesh(ref, mode):
    """Zero-area triangles (repeated and collinear vertices), a zero-length normal, NaN-free but
    degenerate tangents and a zero-scale node: finite HDR, and the good triangle still renders."""
    pos = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0],  # a good triangle
                    [0.5, 0.5, 0.1], [0.5, 0.5, 0.1], [0.5, 0.5, 0.1],  # all three vertices equal
                    [-1, 0, 0.2], [0, 0, 0.2], [1, 0, 0.2]], np.float32)  # collinear
    nrm = np.array([[0, 0, 1], [0, 0, 0], [0, 0, 1]] + [[0, 0, 0]] * 6, np.float32)  # zero-length normals
    prim = Primitive(positions=pos, indices=np.arange(9, dtype=np.uint32), normals=nrm,
                     tangents=np.zeros((9, 4), np.float32), texcoord0=np.zeros((9, 2), np.float32))
    w = ref.world_of((prim, ref.material((0.8, 0.8, 0.8), 0.0, 0.5)),
                     (uv_sphere(1.0, 8, 16), ref.material(), Transform(scale=np.zeros(3))),
                     (uv_sphere(1.0, 8, 16), ref.material(),
                      Transform(scale=np.array([1.0, 0.0, 1.0]), translation=np.array([0.0, -0.5, 0.5]))))
    w.create_entity(Transform(translation=np.array([0.0, 0.0, 1.0])), PointLight((1, 1, 1), 3.0))
    _, hdr, depth = render(ref, w, ref.camera((0, 0, 3.0), (0, 0, 0)), mode)
    ref.assert_finite_hdr(hdr, "degenerate")
    assert hdr.max() > 0.05 and (depth is None or (depth > 0).sum() > 200)


@pytest.mark.gpu
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("scale,near", [(1e4, 10.0), (1e-4, 1e-7), (1.0, 1e-5)], ids=["huge", "tiny", "near1e-5"])
def test_scene_scale(ref, mode, scale, near):
    """A sun-lit sphere of radius ``scale`` seen from 3.5 x scale (near ``near``, infinite far): the
    image is scale invariant, so it must match numpy within 2/255 (display sense) at every scale."""
    base = (0.8, 0.3, 0.2)
    c = np.array([0.3, -0.2, 0.1]) * scale
    w = ref.world_of((uv_sphere(1.0, 128, 256), ref.material(base, 0.0, 0.5),
                      Transform(translation=c, scale=np.full(3, scale))))
    w.create_entity(Transform(translation=c + np.array([1.5, 1.5, 1.5]) * scale), PointLight((1, 1, 1), 0.0))
    cam = ref.camera(tuple(c + np.array([0.0, 0.35, 3.5]) * scale), tuple(c), znear=near)
    _, hdr, depth = render(ref, w, cam, mode, size=(96, 96))
    ref.assert_finite_hdr(hdr, f"scale {scale}")
    need_depth(ref, depth)
    err = sphere_error(ref, hdr, depth, cam, c, scale, np.asarray(base), 0.0, 0.5)
    print(f"\n{mode} scale {scale:g} near {near:g}: max error {err:.3f}/255")
    assert err <= 2.0
