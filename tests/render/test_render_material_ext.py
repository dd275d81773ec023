"""The KHR_materials_* lobes against float64 numpy references of their specifications (brdf_ext_reference.py).

A unit sphere (uv_sphere(1, 128, 256)) lit by the sun alone (no environment, ambient 0, tonemap "none")
at 96x96; each pixel's position and normal are the analytic ray-sphere hit (so the test runs on GL,
where depth cannot be read back). The reference takes the material as the G-buffer stores it (base
colour through rgba8unorm-srgb, roughness/metallic through rgba8unorm, as test_render_analytic.py);
the extension factors come from the material table exactly. The sheen reference integrates E(N.V) and
E(N.L) exactly instead of reading the 64x64 half-float LUT. Mask: N.V > 0.2, 2 pixels from the silhouette.

Tolerance: display max |clamp(gpu) - clamp(ref)| <= 2/255 (as the core BRDF's analytic test) and HDR
|gpu - ref| <= 3/255 x max(1, ref): the visibility path's normals, interpolated from barycentrics the resolve
reconstructs from the pixel ray, differ from the raster ones by a few 1e-4, which the coat of roughness 0.15
(alpha 0.0225, a highlight peak of D ~ 600) turns into 2.6/255 at its peak. The measured errors are printed
(docs/rendering.md lists them).
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from benzin.render.settings import Sun
from benzin.scene import uv_sphere
from benzin.scene.material_ext import Clearcoat, Iridescence, Sheen, Specular

_spec = importlib.util.spec_from_file_location("brdf_ext_reference", Path(__file__).parent / "brdf_ext_reference.py")
X = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(X)

SIZE = (96, 96)
EYE = (0.0, 0.35, 3.5)
SUN = Sun(direction=(-0.4, -0.6, -0.7), color=(1.0, 0.95, 0.9), intensity=3.0)
BASE, ROUGH = (0.6, 0.1, 0.08), 0.5

CASES = {  # name -> (Material keyword arguments, reference ext dict)
    "clearcoat": (dict(clearcoat=Clearcoat(1.0, roughness=0.3)), dict(clearcoat=(1.0, 0.3, 0.04))),
    "clearcoat_half_ior": (dict(clearcoat=Clearcoat(0.5, roughness=0.15), ior=2.0),
                           dict(clearcoat=(0.5, 0.15, 1 / 9), f0=1 / 9)),
    "sheen": (dict(sheen=Sheen((1.0, 0.3, 0.3), roughness=0.5)), dict(sheen=((1.0, 0.3, 0.3), 0.5))),
    "sheen_rough": (dict(sheen=Sheen((0.3, 0.9, 0.5), roughness=1.0)), dict(sheen=((0.3, 0.9, 0.5), 1.0))),
    "specular": (dict(specular=Specular(0.5, color=(1.0, 0.5, 0.2))),
                 dict(specular_weight=0.5, f0=0.04 * np.array([1.0, 0.5, 0.2]))),
    "specular_color_over_1": (dict(specular=Specular(1.0, color=(30.0, 2.0, 1.0))),
                              dict(f0=np.minimum(0.04 * np.array([30.0, 2.0, 1.0]), 1.0))),
    "ior": (dict(ior=1.0), dict(f0=0.0)),
    "iridescence": (dict(iridescence=Iridescence(1.0, thickness_max=400.0)), dict(iridescence=(1.0, 400.0, 1.3))),
}


_REFERENCES = {}  # (case, mask) -> (reference, reference without the extension): the sheen integral is costly


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 128, 256)


def render(ref, sphere, mat_kw, geometry="raster", lighting="compute"):
    from benzin.scene.model import Primitive

    r = ref.renderer(SIZE, lighting=lighting, geometry=geometry, sun=SUN)
    cam = ref.camera(EYE, (0.0, 0.0, 0.0), znear=1e-3)
    world = ref.world_of((Primitive(**{**sphere.__dict__}), ref.material(BASE, 0.0, ROUGH, **mat_kw)))
    r.render(world, cam, want_hdr=True)
    return r, cam, r.read_hdr()[..., :3].astype(np.float64)


@pytest.mark.gpu
@pytest.mark.parametrize("case,geometry", [(c, g) for c in sorted(CASES) for g in ("raster", "visibility")]
                         + [("clearcoat_half_ior", "compute"), ("sheen", "compute")])  # its resolve writes gb.ext too
def test_lobe_matches_specification(ref, sphere, case, geometry):
    mat_kw, ext = CASES[case]
    r, cam, hdr = render(ref, sphere, mat_kw, geometry)
    lighting = next(p for p in r.plan.describe().splitlines() if " lighting " in p)
    assert "SHADE_EXT=1" in lighting and "gb.ext" in r.plan.describe()
    p, n, v, covered = ref.unit_sphere_hits(cam, *SIZE)
    mask = ref.erode(covered & (np.sum(n * v, -1) > 0.2), 2)
    key = (case, mask.tobytes())  # the same analytic hits for every geometry path: one float64 reference
    if key not in _REFERENCES:
        l = -np.asarray(SUN.direction, np.float64)
        l = np.broadcast_to(l / np.linalg.norm(l), n.shape)
        light = np.asarray(SUN.color) * SUN.intensity
        base_q, rough_q = ref.srgb8_roundtrip(BASE), float(ref.unorm8(ROUGH))
        _REFERENCES[key] = (X.shade_ext(base_q, 0.0, rough_q, n[mask], v[mask], l[mask], light, ext),
                            X.shade_ext(base_q, 0.0, rough_q, n[mask], v[mask], l[mask], light, {}))
    want, plain = _REFERENCES[key]
    got = hdr[mask]
    disp = np.abs(np.clip(got, 0, 1) - np.clip(want, 0, 1))
    rel = np.abs(got - want) / np.maximum(1.0, want)
    effect = np.abs(np.clip(want, 0, 1) - np.clip(plain, 0, 1)).max()
    print(f"\n{case} {geometry}: display max {disp.max() * 255:.3f}/255 mean {disp.mean() * 255:.4f}/255, "
          f"HDR max {rel.max() * 255:.3f}/255; the lobe changes the image by up to {effect * 255:.1f}/255")
    assert effect > 6 / 255, "the case must actually exercise its extension"
    assert disp.max() <= 2 / 255 and rel.max() <= 3 / 255


@pytest.mark.gpu
def test_fragment_lighting_and_forward_blend_agree(ref, sphere):
    """The fragment lighting variant and a BLEND material (forward pass) shade the lobes like compute."""
    kw = dict(clearcoat=Clearcoat(1.0, roughness=0.3), sheen=Sheen((1.0, 0.3, 0.3), roughness=0.5))
    _, _, a = render(ref, sphere, kw)
    _, _, b = render(ref, sphere, kw, lighting="fragment")
    _, _, c = render(ref, sphere, dict(kw, alpha_mode="BLEND"))
    assert np.abs(a - b).max() <= 1 / 255
    covered = a.max(-1) > 0
    # forward: the unquantised base colour and roughness (no G-buffer), so within the 8-bit steps
    assert np.abs(a - c)[ref.erode(covered, 2)].max() <= 3 / 255


@pytest.mark.gpu
def test_scenes_without_extensions_pay_nothing(ref, sphere):
    from benzin.scene.model import Primitive

    r = ref.renderer(SIZE, sun=SUN)
    world = ref.world_of((Primitive(**{**sphere.__dict__}), ref.material(BASE, 0.0, ROUGH)))
    r.render(world, ref.camera(EYE, (0, 0, 0)))
    text = r.describe()
    for absent in ("gb.ext", "brdf_lut", "SHADE_EXT", "transmission", "MATERIAL_EXT", "ANISOTROPY",
                   "DIFFUSE_TRANSMISSION"):
        assert absent not in text, absent
