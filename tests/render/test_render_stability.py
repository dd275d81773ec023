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
PATHS = MODES + ["compute+visibility"]  # every lighting variant and both geometry paths


def sky():
    return np.ones((16, 32, 3), np.float32) * np.linspace(2.0, 0.1, 16, dtype=np.float32)[:, None, None]


def render(ref, world, cam, mode="compute", size=(64, 64), **kw):
    """``mode``: a lighting mode, with "+visibility" for the visibility-buffer geometry path."""
    lighting, _, geometry = mode.partition("+")
    # The references are the unshadowed float64 BRDF: shadows off (their own stiff cases, 1 cm to 10 km
    # scenes, are test_render_shadow_stiff.py's; the degenerate scene's disk truly shadows its triangle).
    kw.setdefault("shadows", "none")
    r = ref.renderer(size, lighting=lighting, geometry=geometry or "raster", sun=kw.pop("sun", SUN), **kw)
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


def plane_hits(ref, cam, size, half):
    """(hit points, mask) of the camera rays on the plane y = 0 inside |x|, |z| < half, float64."""
    origins, dirs = ref.camera_rays(cam, *size)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -origins[..., 1] / dirs[..., 1]
    p = origins + t[..., None] * dirs
    inside = (t > 0) & (np.abs(p[..., 0]) < half) & (np.abs(p[..., 2]) < half)
    return p, ref.erode(inside, 2)


@pytest.mark.gpu
@pytest.mark.parametrize("mode", ["compute", "compute+visibility"])
@pytest.mark.parametrize("broken", ["zero normals", "singular scale"])
def test_normal_fallback_faces_the_viewer(ref, mode, broken):
    """A quad whose normals are unusable (all zero, or a node scale of 0 along its normal, which makes
    the normal matrix singular) under a point light: the fallback (the face normal from the position
    derivatives) faces the viewer, so the quad is lit as the float64 BRDF with the true normal +Y says:
    mean HDR within 1 %, every pixel within 2/255 (display sense). It used to face away: black (0.0)."""
    prim = quad(2.0, plane="xz")
    if broken == "zero normals":
        prim.normals = np.zeros_like(prim.normals)
        tr = Transform()
    else:
        tr = Transform(scale=np.array([1.0, 0.0, 1.0]))
    base = (0.8, 0.8, 0.8)
    w = ref.world_of((prim, ref.material(base, 0.0, 0.5), tr))
    light = np.array([0.3, 1.0, 0.4])
    w.create_entity(Transform(translation=light), PointLight((1, 1, 1), 3.0))
    cam = ref.camera((0.0, 2.5, 2.5), (0.0, 0.0, 0.0))
    size = (64, 64)
    _, hdr, _ = render(ref, w, cam, mode, size=size, sun=Sun(intensity=0.0))
    ref.assert_finite_hdr(hdr, broken)
    p, mask = plane_hits(ref, cam, size, 1.0)
    n = np.broadcast_to(np.array([0.0, 1.0, 0.0]), p.shape)
    want = ref.shade_point(ref.srgb8_roundtrip(base), 0.0, float(ref.unorm8(0.5)), p, n, ref.eye_of(cam), light,
                           (1, 1, 1), 3.0)
    got_mean, want_mean = hdr[mask].mean(), want[mask].mean()
    err = np.abs(np.clip(hdr[mask], 0, 1) - np.clip(want[mask], 0, 1)).max() * 255
    print(f"\n{mode} {broken}: mean HDR {got_mean:.4f} (float64 {want_mean:.4f}), max {err:.2f}/255, "
          f"{mask.sum()} px")
    assert mask.sum() > 1000
    assert abs(got_mean / want_mean - 1) <= 0.01
    assert err <= 2.0


@pytest.mark.gpu
@pytest.mark.parametrize("mode", MODES)
def test_degenerate_mesh(ref, mode):
    """Zero-area triangles (repeated and collinear vertices), a zero-length normal, NaN-free but
    degenerate tangents, a zero-scale node and a sphere flattened into a disk (singular normal matrix):
    finite HDR; the good triangle (normals +Z, 0, +Z: +Z wherever interpolated) and the disk (fallback
    normal, facing the viewer: +Y) match the float64 BRDF under the sun and the point light within
    2/255 (display sense) and their mean radiance within 1 %."""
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
    light = np.array([0.0, 0.0, 1.0])
    w.create_entity(Transform(translation=light), PointLight((1, 1, 1), 3.0))
    cam = ref.camera((0, 0, 3.0), (0, 0, 0))
    _, hdr, _ = render(ref, w, cam, mode)
    ref.assert_finite_hdr(hdr, "degenerate")
    origins, dirs = ref.camera_rays(cam, 64, 64)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_tri = -origins[..., 2] / dirs[..., 2]  # plane z = 0
        t_disk = (-0.5 - origins[..., 1]) / dirs[..., 1]  # plane y = -0.5
    p_tri, p_disk = origins + t_tri[..., None] * dirs, origins + t_disk[..., None] * dirs
    in_tri = (p_tri[..., 1] > -1) & (np.abs(p_tri[..., 0]) < (1 - p_tri[..., 1]) / 2)
    in_disk = (t_disk > 0) & (p_disk[..., 0] ** 2 + (p_disk[..., 2] - 0.5) ** 2 < 0.95)
    eye, rough = ref.eye_of(cam), float(ref.unorm8(0.5))
    for name, p, normal, base, mask in (
            ("triangle", p_tri, (0, 0, 1), (0.8, 0.8, 0.8), in_tri & ~(in_disk & (t_disk < t_tri))),
            ("disk", p_disk, (0, 1, 0), ref.material().base_color_factor[:3], in_disk & ~(in_tri & (t_tri < t_disk)))):
        mask, b = ref.erode(mask, 1), ref.srgb8_roundtrip(base)
        n = np.broadcast_to(np.asarray(normal, np.float64), p.shape)
        want = (ref.shade_sun(b, 0.0, rough, p, n, eye, SUN.direction, SUN.color, SUN.intensity)
                + ref.shade_point(b, 0.0, rough, p, n, eye, light, (1, 1, 1), 3.0))
        err = np.abs(np.clip(hdr[mask], 0, 1) - np.clip(want[mask], 0, 1)).max() * 255
        ratio = hdr[mask].mean() / want[mask].mean()
        print(f"\n{mode} degenerate mesh, {name}: {mask.sum()} px, max {err:.2f}/255, mean ratio {ratio:.4f}")
        assert mask.sum() > 30 and err <= 2.0 and abs(ratio - 1) <= 0.01


SCALE_LIGHT = (np.array([1.5, 1.5, 1.5]), (1.0, 0.9, 0.8), 6.0)  # offset, colour, intensity at scale 1


def scaled_sphere(ref, mode, scale, near, size=(96, 96)):
    """A sphere of radius ``scale`` lit by the sun and a point light of 6 x scale^2 cd at 1.5 x scale (so
    its irradiance does not depend on the scale), seen from 3.5 x scale. Returns (hdr, reference, mask)
    with the reference the float64 glTF BRDF at the analytic ray-sphere hits (no depth read-back)."""
    base = (0.8, 0.3, 0.2)
    c = np.array([0.3, -0.2, 0.1]) * scale
    offset, colour, intensity = SCALE_LIGHT
    w = ref.world_of((uv_sphere(1.0, 128, 256), ref.material(base, 0.0, 0.5),
                      Transform(translation=c, scale=np.full(3, scale))))
    w.create_entity(Transform(translation=c + offset * scale), PointLight(colour, intensity * scale * scale))
    cam = ref.camera(tuple(c + np.array([0.0, 0.35, 3.5]) * scale), tuple(c), znear=near)
    _, hdr, _ = render(ref, w, cam, mode, size=size)
    ref.assert_finite_hdr(hdr, f"scale {scale}")
    origins, dirs = ref.camera_rays(cam, *size)
    p, n, hit = ref.ray_sphere(origins, dirs, c, scale)
    mask = ref.erode(hit & (-np.sum(n * dirs, -1) > 0.2), 2)
    eye = ref.eye_of(cam)
    b, rough = ref.srgb8_roundtrip(base), float(ref.unorm8(0.5))
    want = (ref.shade_sun(b, 0.0, rough, p, n, eye, SUN.direction, SUN.color, SUN.intensity)
            + ref.shade_point(b, 0.0, rough, p, n, eye, c + offset * scale, colour, intensity * scale * scale))
    return hdr, want, mask


@pytest.mark.gpu
@pytest.mark.parametrize("mode", PATHS)
@pytest.mark.parametrize("scale,near", [(1e-8, 1e-11), (1e-4, 1e-7), (1.0, 1e-5), (1e4, 10.0), (1e8, 1e5)],
                         ids=["1e-8", "1e-4", "near1e-5", "1e4", "1e8"])
def test_scene_scale(ref, mode, scale, near):
    """The sun- and point-lit sphere is scale invariant from 1e-8 to 1e8 (near plane 1e-3 x scale, and 1e-5
    at scale 1): within 2/255 (display sense) of the float64 BRDF at every scale, and, where the near plane
    scales too, within 1e-3 relative (x max(1, ref)) of the same render at scale 1 on every pixel
    (measured: one rgba16float rounding, 2.4e-4, at most; the near-1e-5 case's depth precision differs
    by design, and on OpenGL, which stores depth through [-1, 1], by 0.8 %). The distance guard is
    relative to the view distance, so nothing is darkened at 1e-8 (the absolute d^2 >= 1e-8 it replaces
    took 77-92 % of the light below scale 1e-5)."""
    hdr, want, mask = scaled_sphere(ref, mode, scale, near)
    unit, _, _ = scaled_sphere(ref, mode, 1.0, 1e-3)
    assert mask.sum() > 2000 and want[mask].max() > 0.5
    err = np.abs(np.clip(hdr[mask], 0, 1) - np.clip(want[mask], 0, 1)).max() * 255
    rel = (np.abs(hdr - unit) / np.maximum(1.0, unit))[mask]
    print(f"\n{mode} scale {scale:g} near {near:g}: max error {err:.3f}/255 against float64; against scale 1: "
          f"mean {rel.mean():.2e}, max {rel.max():.2e} relative; mean radiance "
          f"{hdr[mask].mean():.4f} (float64 {want[mask].mean():.4f})")
    assert err <= 2.0
    if np.isclose(near, 1e-3 * scale):
        assert rel.max() <= 1e-3
