"""KHR_materials_anisotropy and KHR_materials_diffuse_transmission against float64 numpy references of the
extensions' BRDFs (brdf_ext_reference.py), under a point light.

A unit sphere (uv_sphere(1, 128, 256): its tangent is dP/dphi, T = (-sin phi, 0, -cos phi), bitangent
N x T towards +v's north) lit by one point light (inverse square, no range) at 96x96; positions and normals
are the analytic ray-sphere hits, the direction T rotated by anisotropyRotation towards the bitangent.
The material is taken as the G-buffer stores it (base colour through rgba8unorm-srgb, roughness through
rgba8unorm); the direction rides in gb.ext as 2 x 16-bit octahedral (~3e-5 rad).

Tolerance (as the other lobes, test_render_material_ext.py): display max |clamp(gpu) - clamp(ref)| <= 2/255,
HDR |gpu - ref| <= 3/255 x max(1, ref). The stiff case (roughness 0.1, strength 1: alpha_b 0.01, a line
of highlight whose peak is 21 in HDR) is bounded by display 8/255, HDR 14/255 x max(1, ref): there the
reference itself moves by 5.9/255 when the normals are perturbed by 1e-4 rad (the G-buffer's oct16f normals
and the 256-segment mesh's interpolated normals are that far from the analytic ones) and by 18/255 when
the direction turns by 5e-4 rad (why it gets 16 bits).
Mask: N.V > 0.2, 2 pixels from the silhouette. The measured errors are printed (docs/rendering.md).
Diffuse transmission: the same sphere lit from behind (most visible pixels have N.L < 0, the left limb
N.L > 0) and from the front, bounds as the other lobes (display 2/255, HDR 3/255 x max(1, ref)).
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from benzin.render.settings import Sun
from benzin.scene import PointLight, Transform, uv_sphere
from benzin.scene.material_ext import Anisotropy, Clearcoat, DiffuseTransmission

_spec = importlib.util.spec_from_file_location("brdf_ext_reference", Path(__file__).parent / "brdf_ext_reference.py")
X = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(X)

SIZE = (96, 96)
EYE = (0.0, 0.35, 3.5)
LIGHT = dict(position=(1.6, 1.4, 2.4), color=(1.0, 0.95, 0.9), intensity=18.0)
BEHIND = dict(LIGHT, position=(-2.2, 0.8, -2.4))
BASE = (0.6, 0.1, 0.08)

CASES = {  # name -> (metallic, roughness, strength, rotation, (display, HDR) bounds /255)
    "dielectric_s0.6": (0.0, 0.4, 0.6, 0.0, (2.0, 3.0)),
    "dielectric_s1_rot45": (0.0, 0.3, 1.0, np.pi / 4, (2.0, 3.0)),
    "metal_s0.8_rot90": (1.0, 0.35, 0.8, np.pi / 2, (2.0, 3.0)),
    "stiff_metal_r0.1_s1": (1.0, 0.1, 1.0, np.pi / 6, (8.0, 14.0)),
}


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 128, 256)


def _direction(n, rotation):
    """uv_sphere's tangent frame at unit normals n, the direction rotated from T towards B."""
    phi = np.arctan2(-n[..., 2], n[..., 0])
    t = np.stack([-np.sin(phi), np.zeros_like(phi), -np.cos(phi)], -1)
    b = np.cross(n, t)
    return np.cos(rotation) * t + np.sin(rotation) * b


def render(ref, sphere, mat_kw, metallic, rough, geometry="raster", lighting="compute", light=LIGHT):
    from benzin.scene.model import Primitive

    r = ref.renderer(SIZE, lighting=lighting, geometry=geometry, shadows="none")
    cam = ref.camera(EYE, (0.0, 0.0, 0.0), znear=1e-3)
    world = ref.world_of((Primitive(**{**sphere.__dict__}), ref.material(BASE, metallic, rough, **mat_kw)))
    world.create_entity(Transform(translation=np.array(light["position"])),
                        PointLight(light["color"], light["intensity"], None))
    r.render(world, cam, want_hdr=True)
    return r, cam, r.read_hdr()[..., :3].astype(np.float64)


def _reference(ref, cam, metallic, rough, ext, light=LIGHT):
    p, n, v, covered = ref.unit_sphere_hits(cam, *SIZE)
    mask = ref.erode(covered & (np.sum(n * v, -1) > 0.2), 2)
    to_l = np.asarray(light["position"]) - p[mask]
    d2 = np.sum(to_l * to_l, -1, keepdims=True)
    radiance = np.asarray(light["color"]) * light["intensity"] / d2
    base_q, rough_q = ref.srgb8_roundtrip(BASE), float(ref.unorm8(rough))
    ext = dict(ext)
    if "anisotropy" in ext:
        ext["anisotropy"] = (ext["anisotropy"][0], _direction(n[mask], ext["anisotropy"][1]))
    out = X.shade_ext(base_q, metallic, rough_q, n[mask], v[mask], to_l / np.sqrt(d2), radiance, ext)
    return mask, out


@pytest.mark.gpu
@pytest.mark.parametrize("case,geometry", [(c, g) for c in sorted(CASES) for g in ("raster", "visibility")]
                         + [("dielectric_s1_rot45", "compute")])
def test_anisotropy_matches_specification(ref, sphere, case, geometry):
    metallic, rough, strength, rotation, (disp_bound, hdr_bound) = CASES[case]
    r, cam, hdr = render(ref, sphere, dict(anisotropy=Anisotropy(strength, rotation)), metallic, rough, geometry)
    text = r.plan.describe()
    assert "ANISOTROPY=1" in text and "gb.ext" in text
    mask, want = _reference(ref, cam, metallic, rough, {"anisotropy": (strength, rotation)})
    _, plain = _reference(ref, cam, metallic, rough, {})
    got = hdr[mask]
    disp = np.abs(np.clip(got, 0, 1) - np.clip(want, 0, 1))
    rel = np.abs(got - want) / np.maximum(1.0, want)
    effect = np.abs(np.clip(want, 0, 1) - np.clip(plain, 0, 1)).max()
    print(f"\n{case} {geometry}: display max {disp.max() * 255:.3f}/255 mean {disp.mean() * 255:.4f}/255, "
          f"HDR max {rel.max() * 255:.3f}/255; anisotropy changes the image by up to {effect * 255:.1f}/255")
    assert effect > 20 / 255, "the case must actually exercise the anisotropic lobe"
    assert disp.max() <= disp_bound / 255 and rel.max() <= hdr_bound / 255


def test_reference_at_strength_zero_is_isotropic_ggx():
    """The float64 formulas themselves: strength 0 is the isotropic GGX lobe (any direction in the plane)
    wherever the extension's clamp of V at 1 is inactive (the shader takes the isotropic branch at strength 0;
    where V > 1, grazing N.L N.V, the anisotropic lobe is the clamped one)."""
    rng = np.random.default_rng(3)
    n = np.tile([0.0, 0.0, 1.0], (2000, 1))
    v, l = (X._unit(rng.normal(size=(2000, 3)) * [1, 1, 0] + [0, 0, 1.2]) for _ in range(2))
    t = X._unit(np.cross(n, rng.normal(size=(2000, 3))))
    nl, nv = np.clip(X._dot(n, l), 0, 1), np.maximum(X._dot(n, v), 1e-4)
    for alpha in (0.01, 0.2, 0.7, 1.0):
        a, b = X.ggx_aniso(n, v, l, t, alpha, 0.0), X.ggx(n, v, l, alpha)
        a2 = alpha * alpha
        vis = 0.5 / (nl * np.sqrt(nv * nv * (1 - a2) + a2) + nv * np.sqrt(nl * nl * (1 - a2) + a2))
        free = vis <= 1.0
        assert free.mean() > 0.5 and ((~free).any() or alpha > 0.5), alpha  # both regimes where V can pass 1
        # 1e-10: the isotropic form's 1 - (N.H)^2 (1 - alpha^2) cancels to ~4e-12 relative at alpha 0.01
        assert np.allclose(a[free], b[free], rtol=1e-10, atol=0), alpha
        assert np.allclose(a[~free], (b / vis)[~free], rtol=1e-10, atol=0), alpha  # the clamped lobe: V = 1


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_strength_zero_renders_the_isotropic_material(ref, sphere, geometry):
    """anisotropyStrength 0 (rotation and all) shades as the same material without the extension, through
    the extension permutation (gb.ext, SHADE_EXT); a clearcoat-0 material is the same extension path without
    anisotropy, so the two must agree exactly; the core path without extensions to one half-float step."""
    _, _, a = render(ref, sphere, dict(anisotropy=Anisotropy(0.0, 1.0), clearcoat=Clearcoat(0.0)), 0.0, 0.4,
                     geometry)
    _, _, b = render(ref, sphere, dict(clearcoat=Clearcoat(0.0)), 0.0, 0.4, geometry)
    _, _, c = render(ref, sphere, {}, 0.0, 0.4, geometry)
    print(f"\n{geometry}: |strength 0 - clearcoat 0| max {np.abs(a - b).max():.3g}, "
          f"|strength 0 - plain| max {np.abs(a - c).max():.3g} (HDR)")
    assert np.array_equal(a, b)
    # the core BRDF path (no extension) rounds differently: at most one rgba16float step (GL: 1.2e-4 at ~0.2)
    assert np.abs(a - c).max() <= 2.0 ** -10 * max(1.0, c.max())


@pytest.mark.gpu
def test_plain_scene_and_other_extensions_leave_anisotropy_out(ref, sphere):
    """The permutation costs nothing where no material has the extension: no ANISOTROPY define anywhere."""
    for kw in ({}, dict(clearcoat=Clearcoat(1.0, roughness=0.3))):
        r, _, _ = render(ref, sphere, kw, 0.0, 0.4)
        assert "ANISOTROPY" not in r.plan.describe()


def _bent_reflection(n, v, t, strength, roughness):
    """The reference renderer's environment direction for anisotropy (getIBLRadianceAnisotropy): the normal
    bent towards v's projection on the plane across the grooves, by (1 - strength (1 - roughness))^4."""
    b = np.cross(n, t)
    a_normal = np.cross(np.cross(b, v), b)
    k = (1 - strength * (1 - roughness)) ** 4
    bent = X._unit(a_normal + k * (n - a_normal))
    return 2 * np.sum(bent * v, -1, keepdims=True) * bent - v


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_environment_uses_the_bent_normal(ref, sphere, geometry):
    """A mirror metal (roughness 0: the cube's mip 0) under an environment linear in y, L = 0.6 + 0.4 y, no
    other light: each pixel is L at the reflected direction times the split-sum factor of N.V alone, so the
    ratio anisotropic / isotropic (strength 0, the same extension path) is the ratio of L at the bent-normal
    reflection to L at the mirror reflection. Tolerance 0.03 on the ratio (the 64-texel cube's bilinear
    lookup of a linear function; measured is printed)."""
    from benzin.scene import Environment
    from benzin.scene.model import Primitive

    equirect_y = np.cos(np.pi * (np.arange(32) + 0.5) / 32)  # rows from +y (top) to -y
    sky = np.repeat((0.6 + 0.4 * equirect_y)[:, None, None], 64, 1).repeat(3, 2).astype(np.float32)
    strength, rotation = 0.7, np.pi / 3
    images = []
    for s in (strength, 0.0):
        r = ref.renderer(SIZE, geometry=geometry, shadows="none", sun=Sun(intensity=0.0), cube_size=64)
        cam = ref.camera(EYE, (0.0, 0.0, 0.0), znear=1e-3)
        world = ref.world_of((Primitive(**{**sphere.__dict__}),
                              ref.material((1.0, 1.0, 1.0), 1.0, 0.0, anisotropy=Anisotropy(s, rotation))))
        world.create_entity(Environment(sky))
        r.render(world, cam, want_hdr=True)
        images.append(r.read_hdr()[..., :3].astype(np.float64))
    p, n, v, covered = ref.unit_sphere_hits(cam, *SIZE)
    mask = ref.erode(covered & (np.sum(n * v, -1) > 0.2), 2)
    nm, vm = n[mask], v[mask]
    want = (0.6 + 0.4 * _bent_reflection(nm, vm, _direction(nm, rotation), strength, 0.0)[:, 1]) / (
        0.6 + 0.4 * (2 * np.sum(nm * vm, -1) * nm[:, 1] - vm[:, 1]))
    got = images[0][mask].mean(-1) / np.maximum(images[1][mask].mean(-1), 1e-6)
    err = np.abs(got - want)
    print(f"\n{geometry}: ratio error max {err.max():.4f} mean {err.mean():.5f}; the bend changes it by up to "
          f"{np.abs(want - 1).max():.3f}")
    assert np.abs(want - 1).max() > 0.3, "the bent normal must change the image"
    assert err.max() <= 0.03


DT_CASES = {  # name -> (factor, colour, metallic, roughness, light)
    "dt_half_behind": (0.5, (0.2, 0.9, 0.3), 0.0, 0.5, BEHIND),
    "dt_full_behind": (1.0, (1.0, 0.5, 0.2), 0.0, 0.8, BEHIND),
    "dt_half_front": (0.5, (0.2, 0.9, 0.3), 0.0, 0.5, LIGHT),
}


@pytest.mark.gpu
@pytest.mark.parametrize("case,geometry", [(c, g) for c in sorted(DT_CASES) for g in ("raster", "visibility")])
def test_diffuse_transmission_matches_specification(ref, sphere, case, geometry):
    factor, color, metallic, rough, light = DT_CASES[case]
    kw = dict(diffuse_transmission=DiffuseTransmission(factor, color=color))
    r, cam, hdr = render(ref, sphere, kw, metallic, rough, geometry, light=light)
    assert "DIFFUSE_TRANSMISSION=1" in r.plan.describe()
    mask, want = _reference(ref, cam, metallic, rough, {"diffuse_transmission": (factor, color)}, light)
    _, plain = _reference(ref, cam, metallic, rough, {}, light)
    got = hdr[mask]
    disp = np.abs(np.clip(got, 0, 1) - np.clip(want, 0, 1))
    rel = np.abs(got - want) / np.maximum(1.0, want)
    effect = np.abs(np.clip(want, 0, 1) - np.clip(plain, 0, 1)).max()
    print(f"\n{case} {geometry}: display max {disp.max() * 255:.3f}/255 mean {disp.mean() * 255:.4f}/255, "
          f"HDR max {rel.max() * 255:.3f}/255; diffuse transmission changes the image by up to {effect * 255:.1f}/255")
    assert effect > 20 / 255, "the case must actually exercise the transmitted lobe"
    assert disp.max() <= 2 / 255 and rel.max() <= 3 / 255


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_diffuse_transmission_through_a_volume(ref, geometry):
    """KHR_materials_diffuse_transmission + KHR_materials_volume: the transmitted lobe attenuated by
    attenuationColor^(d / attenuationDistance) over d = thicknessFactor x the draw's mean scale (the
    reference renderer's applyVolumeAttenuation of diffuse_btdf): a sphere of radius 0.5 drawn at scale 2
    (the unit sphere of the reference), thickness 0.25 (0.5 in the world), distance 0.4: T = colour^1.25."""
    from benzin.scene.material_ext import Volume
    from benzin.scene.model import Primitive

    factor, color, rough, att = 1.0, (1.0, 0.9, 0.8), 0.8, np.array([0.9, 0.5, 0.2])
    vol = Volume(thickness=0.25, attenuation_distance=0.4, attenuation_color=tuple(att))
    mat = ref.material(BASE, 0.0, rough, diffuse_transmission=DiffuseTransmission(factor, color=color), volume=vol)
    r = ref.renderer(SIZE, geometry=geometry, shadows="none")
    cam = ref.camera(EYE, (0.0, 0.0, 0.0), znear=1e-3)
    world = ref.world_of((Primitive(**{**uv_sphere(0.5, 128, 256).__dict__}), mat, Transform(scale=np.full(3, 2.0))))
    world.create_entity(Transform(translation=np.array(BEHIND["position"])),
                        PointLight(BEHIND["color"], BEHIND["intensity"], None))
    r.render(world, cam, want_hdr=True)
    got_all = r.read_hdr()[..., :3].astype(np.float64)
    t = att ** (0.25 * 2.0 / 0.4)
    mask, want = _reference(ref, cam, 0.0, rough, {"diffuse_transmission": (factor, tuple(np.asarray(color) * t))},
                            BEHIND)
    _, unattenuated = _reference(ref, cam, 0.0, rough, {"diffuse_transmission": (factor, color)}, BEHIND)
    _, mesh_scale = _reference(ref, cam, 0.0, rough, {"diffuse_transmission": (factor, tuple(np.asarray(color)
                                                                                           * att ** 0.625))}, BEHIND)
    got = got_all[mask]
    disp = np.abs(np.clip(got, 0, 1) - np.clip(want, 0, 1))
    rel = np.abs(got - want) / np.maximum(1.0, want)
    effect = np.abs(np.clip(want, 0, 1) - np.clip(unattenuated, 0, 1)).max()
    scale_effect = np.abs(np.clip(want, 0, 1) - np.clip(mesh_scale, 0, 1)).max()
    print(f"\nvolume {geometry}: display max {disp.max() * 255:.3f}/255, HDR max {rel.max() * 255:.3f}/255; the "
          f"attenuation changes the image by {effect * 255:.1f}/255, the draw's scale by {scale_effect * 255:.1f}/255")
    assert effect > 20 / 255 and scale_effect > 10 / 255
    assert disp.max() <= 2 / 255 and rel.max() <= 3 / 255


@pytest.mark.gpu
def test_plain_scene_leaves_diffuse_transmission_out(ref, sphere):
    r, _, _ = render(ref, sphere, dict(anisotropy=Anisotropy(0.5)), 0.0, 0.4)
    assert "DIFFUSE_TRANSMISSION" not in r.plan.describe()


@pytest.mark.gpu
def test_forward_and_fragment_paths_agree(ref, sphere):
    """Anisotropy and diffuse transmission together: the fragment lighting variant and a BLEND material
    (forward pass: no G-buffer quantisation) shade like the compute lighting."""
    kw = dict(anisotropy=Anisotropy(0.8, 0.5), diffuse_transmission=DiffuseTransmission(0.5, color=(0.2, 0.9, 0.3)))
    _, _, a = render(ref, sphere, kw, 0.0, 0.4)
    _, _, b = render(ref, sphere, kw, 0.0, 0.4, lighting="fragment")
    _, _, c = render(ref, sphere, dict(kw, alpha_mode="BLEND"), 0.0, 0.4)
    covered = ref.erode(a.max(-1) > 0, 2)
    print(f"\nfragment {np.abs(a - b).max() * 255:.3f}/255, forward {np.abs(a - c)[covered].max() * 255:.3f}/255")
    assert np.abs(a - b).max() <= 1 / 255
    assert np.abs(a - c)[covered].max() <= 3 / 255
