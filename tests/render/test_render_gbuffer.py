"""G-buffer contents for a flat quad that fills the view: the stored texels are the material inputs.

Layout under test (benzin/render/passes/gbuffer.py): gb.albedo rgba8unorm-srgb (base colour,
occlusion in alpha), gb.material rgba8unorm (roughness, metallic, unlit, coverage), gb.normal in the
selected encoding (xyz16f: rgba16float xyz; oct16f: rg16float octahedral; oct8: rg8unorm octahedral
stored * 0.5 + 0.5). Read back through ``Renderer(keep_gbuffer=True)`` so nothing is aliased.
"""

import numpy as np
import pytest

from benzin.render.api.setup_file import rotation_towards
from benzin.color import linear_to_srgb
from benzin.scene import Transform, quad

BASE = (0.8, 0.3, 0.2)
ROUGH, METAL = 0.37, 0.61
NORMALS = {"facing": (0.0, 0.0, 1.0), "tilted": (0.3, -0.4, np.sqrt(1 - 0.25))}


def oct_encode(n):
    n = np.asarray(n, np.float64)
    p = n[:2] / np.abs(n).sum()
    if n[2] < 0:
        p = (1 - np.abs(p[::-1])) * np.where(p >= 0, 1.0, -1.0)
    return p


def oct_decode(e):
    e = np.asarray(e, np.float64)
    n = np.stack([e[..., 0], e[..., 1], 1 - np.abs(e[..., 0]) - np.abs(e[..., 1])], -1)
    t = np.clip(-n[..., 2], 0, 1)
    n[..., 0] += np.where(n[..., 0] >= 0, -t, t)
    n[..., 1] += np.where(n[..., 1] >= 0, -t, t)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def decode(encoding, texel):
    t = texel.astype(np.float64)
    if encoding == "xyz16f":
        return t[..., :3] / np.linalg.norm(t[..., :3], axis=-1, keepdims=True)
    if encoding == "oct16f":
        return oct_decode(t[..., :2])
    return oct_decode(t[..., :2] / 255.0 * 2 - 1)


@pytest.fixture(scope="module")
def gbuffer(ref):
    """Render once per (normal, encoding); a dict of read-back G-buffer textures."""
    out = {}
    r = ref.renderer((48, 40))
    for name, n in NORMALS.items():
        n = np.asarray(n) / np.linalg.norm(n)
        world = ref.world_of((quad(40.0, plane="xy"), ref.material(BASE, METAL, ROUGH),
                              Transform(rotation=rotation_towards(-n))))  # rotates +Z (the quad normal) onto n
        cam = ref.camera((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), yfov=np.radians(60), aspect=48 / 40)
        for enc in ("xyz16f", "oct16f", "oct8"):
            r.settings.normal_encoding = enc
            r.render(world, cam, want_hdr=True)
            out[name, enc] = {k: r.plan.texture(k).read() for k in ("gb.albedo", "gb.normal", "gb.material")}
            out[name, enc]["normal"] = n
            out[name, enc]["format"] = r.plan.resources["gb.normal"].format
    return out


@pytest.mark.gpu
@pytest.mark.parametrize("enc", ["xyz16f", "oct16f", "oct8"])
@pytest.mark.parametrize("which", list(NORMALS))
def test_gbuffer_equals_material_inputs(gbuffer, enc, which):
    """Every pixel is covered (coverage 255); albedo texel = round(linear_to_srgb(base) * 255) +-1 (occlusion 255);
    roughness and metallic = round(x * 255) +-1, unlit 0, coverage 255; the decoded normal equals the
    quad normal within 1e-3 (xyz16f, oct16f) or, for oct8, within the 8-bit octahedral grid's own
    error (the numpy-quantised encoding's error + 1e-3; the texel must equal that quantisation +-1)."""
    g = gbuffer[which, enc]
    alb = g["gb.albedo"].reshape(-1, 4).astype(int)
    want = np.round(linear_to_srgb(np.asarray(BASE)) * 255).astype(int)
    assert np.abs(alb[:, :3] - want).max() <= 1, (alb[:3], want)
    assert (alb[:, 3] == 255).all()
    mat = g["gb.material"].reshape(-1, 4).astype(int)
    assert np.abs(mat[:, 0] - round(ROUGH * 255)).max() <= 1
    assert np.abs(mat[:, 1] - round(METAL * 255)).max() <= 1
    assert (mat[:, 2] == 0).all() and (mat[:, 3] == 255).all()
    n = g["normal"]
    got = decode(enc, g["gb.normal"]).reshape(-1, 3)
    err = np.linalg.norm(got - n, axis=-1).max()
    expected_format = {"xyz16f": "rgba16float", "oct16f": "rg16float", "oct8": "rg8unorm"}[enc]
    assert g["format"] == expected_format
    if enc == "oct8":
        q = np.round((oct_encode(n) * 0.5 + 0.5) * 255)
        assert np.abs(g["gb.normal"].reshape(-1, g["gb.normal"].shape[-1])[:, :2].astype(int) - q).max() <= 1
        bound = np.linalg.norm(oct_decode(q / 255 * 2 - 1) - n) + 1e-3
        print(f"\n{which} {enc}: normal error {err:.2e} (8-bit grid error {bound - 1e-3:.2e})")
        assert err <= bound
    else:
        print(f"\n{which} {enc}: normal error {err:.2e}")
        assert err <= 1e-3
