"""KHR_materials_transmission + _volume against a float64 reference of what the pass computes.

A glass square (1 x 1, facing the camera) in front of an unlit backdrop of one colour, no lights, no
environment: the only light reaching the eye through the glass is the refracted backdrop, so (the reference
renderer's layering, wgsl/transmission_sample.wgsl and shade_ibl_ext):

    transmitted = (1 - R) x base x backdrop x attenuationColor^(thickness / attenuationDistance)
    out = (1 - R) x mix(0, transmitted, transmission)        R = F0 A(N.V, r) + B(N.V, r)

with (A, B) the GGX split-sum integrals (benzin.render.environment.dfg.specular_ab, converged) and the
backdrop's G-buffer value (rgba8unorm-srgb). A uniform backdrop makes the result independent of where the
refracted ray lands and of the blur, so this checks the weighting, the attenuation and the thickness scale;
the refraction offset is checked against the reference renderer (TransmissionTest in test_render_oracle.py).
Tolerance: 2/255 (the LUT's bilinear interpolation and the rgba16float copy are below 1/255).
"""

import numpy as np
import pytest

from benzin.render.environment.dfg import specular_ab
from benzin.render.settings import Sun
from benzin.scene.material_ext import Transmission, Volume

SIZE = (64, 64)
EYE = (0.0, 0.0, 2.2)
BACKDROP = (0.7, 0.5, 0.3)
GLASS = (0.9, 1.0, 0.8)

CASES = {  # name -> (Material keyword arguments, transmission factor, volume attenuation multiplier)
    "thin": (dict(transmission=Transmission(1.0)), 1.0, 1.0),
    "half_rough": (dict(transmission=Transmission(0.5), roughness=0.4), 0.5, 1.0),
    "volume": (dict(transmission=Transmission(1.0), volume=Volume(0.6, attenuation_distance=0.4,
                                                                  attenuation_color=(0.9, 0.5, 0.2))),
               1.0, np.array([0.9, 0.5, 0.2]) ** (0.6 / 0.4)),
    "ior_2": (dict(transmission=Transmission(1.0), ior=2.0), 1.0, 1.0),
}


def _scene(ref, glass_kw):
    from benzin.scene import Transform
    from benzin.scene.primitives import quad

    kw = dict(glass_kw)
    rough = kw.pop("roughness", 0.0)
    back = ref.material(BACKDROP, 0.0, 1.0, unlit=True)
    glass = ref.material(GLASS, 0.0, rough, **kw)
    return ref.world_of((quad(8.0, plane="xy"), back, Transform(translation=(0.0, 0.0, -1.0))),
                        (quad(1.0, plane="xy"), glass)), rough


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_transmitted_light_matches_reference(ref, case, geometry):
    kw, factor, atten = CASES[case]
    world, rough = _scene(ref, kw)
    r = ref.renderer(SIZE, geometry=geometry, sun=Sun(intensity=0.0))
    cam = ref.camera(EYE, (0.0, 0.0, 0.0))
    r.render(world, cam, want_hdr=True)
    plan = r.describe()
    assert "transmission" in plan and "brdf_lut" in plan
    hdr = r.read_hdr()[..., :3].astype(np.float64)
    eye, d = ref.pixel_rays(cam, *SIZE)
    t = -eye[2] / d[..., 2]  # the glass plane z = 0
    hit = eye + d * t[..., None]
    inside = ref.erode((np.abs(hit[..., 0]) < 0.5) & (np.abs(hit[..., 1]) < 0.5), 2)
    n_dot_v = -d[inside][:, 2]
    ior = kw.get("ior", 1.5)
    f0 = ((ior - 1) / (ior + 1)) ** 2
    a, b = specular_ab(n_dot_v, rough)
    one_minus_r = (1 - (f0 * a + b))[:, None]
    backdrop = ref.srgb8_roundtrip(BACKDROP)
    want = one_minus_r * factor * one_minus_r * np.asarray(GLASS) * backdrop * atten
    got = hdr[inside]
    err = np.abs(got - want)
    print(f"\n{case} {geometry}: max {err.max() * 255:.3f}/255 mean {err.mean() * 255:.4f}/255 "
          f"(out {want.min():.3f}..{want.max():.3f}, backdrop alone {backdrop.round(3)})")
    assert np.abs(want - backdrop).max() > 20 / 255  # the glass changes what is seen
    assert err.max() <= 2 / 255
