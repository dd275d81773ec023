"""Small glTF test models from the specification, for the oracle comparison and the tests.

Each checks one rule the Khronos sample models test, built here so that no downloaded asset is
needed (the one exception, the mirrored NormalTangentTest, is derived from the shared sample):

- ``LinearInterpolationTest`` (after Khronos' TextureLinearInterpolationTest): a colour given as a
  factor beside the same colour as the midpoint of a 2x1 texture (emissive and base colour), and
  1-texel checkerboards (a power-of-two one and one benzin must resize) seen minified beside their
  mean as a factor. Filtering, mip generation and resizing must happen on linear values (spec 3.9.2:
  base colour and emissive textures are sRGB-encoded).
- ``TextureTransformClampTest`` (after Khronos' TextureTransformTest): KHR_texture_transform offset,
  rotation and scale on quads whose sampler clamps and has no mipmaps (minFilter LINEAR), so the
  texture's fine markers must stay sharp and the clamped border must extend outside [0, 1].
- ``RoughnessExtremesTest``: spheres of roughness 0 .. 0.3, dielectric and metal, for the mirror
  limit (a roughness-0 lobe gives punctual lights nothing) and float32 stability of tiny alphas.
- ``NormalTangentMirrorUV``: the shared NormalTangentTest with u -> 1 - u: MikkTSpace tangents of
  mirrored UVs have w = -1, and the bumps must still light as in the unmirrored model.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .gltf_write import GltfBuilder
from .oracle_ext_models import EXT_MODELS

UNLIT = "KHR_materials_unlit"
TRANSFORM = "KHR_texture_transform"


def _checker(n: int) -> np.ndarray:
    """n x n RGBA8 checkerboard of 1-texel black and white squares."""
    c = ((np.arange(n)[:, None] + np.arange(n)[None, :]) % 2).astype(np.uint8) * 255
    return np.dstack([c, c, c, np.full_like(c, 255)])


def linear_interpolation_test(path) -> Path:
    from ..scene.primitives import quad, uv_sphere

    b = GltfBuilder("benzin oracle_models")
    sphere = uv_sphere(0.45, 24, 48)
    mid = uv_sphere(0.45, 24, 48)
    mid.texcoord0 = np.full_like(mid.texcoord0, 0.5)  # every texel lookup at the midpoint of the 2 texels
    green2 = np.array([[[0, 0, 0, 255], [0, 255, 0, 255]]], np.uint8)
    white2 = np.array([[[0, 0, 0, 255], [255, 255, 255, 255]]], np.uint8)
    black = {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0, "roughnessFactor": 1.0}
    # Row 1, emissive (base colour black, so only the emission shows): factor 0.5 | 2x1 texture midpoint.
    m_ef = b.material({"pbrMetallicRoughness": black, "emissiveFactor": [0, 0.5, 0]})
    m_et = b.material({"pbrMetallicRoughness": black, "emissiveFactor": [1, 1, 1],
                       "emissiveTexture": {"index": b.texture(green2, min_="linear")}})
    # Row 2, lit base colour: factor 0.5 grey | 2x1 texture midpoint.
    rough = {"metallicFactor": 0.0, "roughnessFactor": 1.0}
    m_bf = b.material({"pbrMetallicRoughness": dict(rough, baseColorFactor=[0.5, 0.5, 0.5, 1])})
    white_tex = b.texture(white2, min_="linear")
    m_bt = b.material({"pbrMetallicRoughness": dict(rough, baseColorTexture={"index": white_tex})})
    b.node(b.mesh(sphere, m_ef), (-0.5, 1.0, 0))
    b.node(b.mesh(mid, m_et), (0.5, 1.0, 0))
    b.node(b.mesh(sphere, m_bf), (-0.5, 0.0, 0))
    b.node(b.mesh(mid, m_bt), (0.5, 0.0, 0))
    # Row 3, minified 1-texel checkerboards (emissive): 0.5 factor | 256^2 | 96^2 (resized by benzin).
    q = quad(0.22, plane="xy")
    m_q = b.material({"pbrMetallicRoughness": black, "emissiveFactor": [0.5, 0.5, 0.5]})
    for i, (mat, n) in enumerate(((m_q, 0), (None, 256), (None, 96))):
        if mat is None:
            mat = b.material({"pbrMetallicRoughness": black, "emissiveFactor": [1, 1, 1],
                              "emissiveTexture": {"index": b.texture(_checker(n))}})
        b.node(b.mesh(q, mat), (-0.7 + 0.7 * i, -0.85, 0))
    return b.write(path)


def _marker_texture(n: int = 128) -> np.ndarray:
    """Grey border, dark blue field, a lighter square in the top-left quarter, thin green markers."""
    img = np.zeros((n, n, 4), np.uint8)
    img[...] = (40, 50, 110, 255)
    b = n // 16
    border = np.ones((n, n), bool)
    border[b:-b, b:-b] = False
    img[border] = (128, 128, 128, 255)
    img[b:n // 2, b:n // 2] = (230, 210, 120, 255)
    for k in range(3):  # 2-texel lines: they vanish into the average once mip 2 or 3 is sampled
        x = n // 2 + n // 8 + k * n // 8
        img[b:n - b, x:x + 2] = (40, 220, 60, 255)
    return img


def texture_transform_clamp_test(path) -> Path:
    from ..scene.primitives import quad

    b = GltfBuilder("benzin oracle_models")
    b.extensions |= {UNLIT, TRANSFORM}
    tex = b.texture(_marker_texture(), wrap="clamp", min_="linear")
    q_half = quad(0.9, plane="xy")
    q_half.texcoord0 = q_half.texcoord0 * 0.5  # UVs (0, 0) .. (0.5, 0.5) as in the Khronos test's top row
    q_full = quad(0.9, plane="xy")
    cases = [(q_half, {"offset": [0.5, 0.0]}), (q_half, {"offset": [0.0, 0.5]}), (q_half, {"offset": [0.5, 0.5]}),
             (q_full, {"rotation": 0.392699}), (q_full, {"scale": [1.5, 1.5]}),
             (q_full, {"offset": [-0.2, -0.1], "rotation": 0.392699, "scale": [1.5, 1.5]})]
    for i, (prim, tt) in enumerate(cases):
        mat = b.material({"pbrMetallicRoughness": {"baseColorTexture": {"index": tex, "extensions": {TRANSFORM: tt}},
                                                   "metallicFactor": 0.0},
                          "extensions": {UNLIT: {}}})
        b.node(b.mesh(prim, mat), (-1.0 + (i % 3), 0.5 - (i // 3), 0))
    return b.write(path)


def roughness_extremes_test(path) -> Path:
    from ..scene.primitives import uv_sphere

    b = GltfBuilder("benzin oracle_models")
    sphere = uv_sphere(0.4, 48, 96)
    for row, metallic in enumerate((0.0, 1.0)):
        for col, rough in enumerate((0.0, 0.01, 0.03, 0.1, 0.3)):
            pbr = {"baseColorFactor": [0.9, 0.6, 0.3, 1], "metallicFactor": metallic, "roughnessFactor": rough}
            mat = b.material({"pbrMetallicRoughness": pbr})
            b.node(b.mesh(sphere, mat), (-2.0 + col, 0.5 - row, 0))
    return b.write(path)


def normal_tangent_mirror_uv(path, source) -> Path | None:
    """NormalTangentTest with TEXCOORD_0.u mirrored (u -> 1 - u); None without the shared sample."""
    import pygltflib

    if source is None or not Path(source).exists():
        return None
    g = pygltflib.GLTF2().load(str(source))
    blob = bytearray(g.binary_blob())
    for mesh in g.meshes:
        for prim in mesh.primitives:
            acc = g.accessors[prim.attributes.TEXCOORD_0]
            view = g.bufferViews[acc.bufferView]
            assert acc.componentType == 5126 and (view.byteStride in (None, 8)), "plain float VEC2 texcoords expected"
            start = (view.byteOffset or 0) + (acc.byteOffset or 0)
            uv = np.frombuffer(blob, np.float32, acc.count * 2, start).reshape(-1, 2).copy()
            uv[:, 0] = 1.0 - uv[:, 0]
            blob[start:start + uv.nbytes] = uv.tobytes()
            if acc.min is not None and acc.max is not None:
                acc.min, acc.max = uv.min(0).tolist(), uv.max(0).tolist()
    g.set_binary_blob(bytes(blob))
    path = Path(path).with_suffix(".glb")
    g.save_binary(str(path))
    return path


MODELS = {
    "LinearInterpolationTest": linear_interpolation_test,
    "TextureTransformClampTest": texture_transform_clamp_test,
    "RoughnessExtremesTest": roughness_extremes_test,
    **EXT_MODELS,  # the PBR extensions (oracle_ext_models.py)
}


def write_all(folder, shared_gltf=None) -> dict:
    """Write every generated model under ``folder``/<name>/; {name: path}."""
    out = {}
    for name, make in MODELS.items():
        d = Path(folder) / name
        d.mkdir(parents=True, exist_ok=True)
        out[name] = make(d / f"{name}.gltf")
    if shared_gltf is not None:
        src = Path(shared_gltf) / "NormalTangentTest" / "glTF-Binary" / "NormalTangentTest.glb"
        d = Path(folder) / "NormalTangentMirrorUV"
        d.mkdir(parents=True, exist_ok=True)
        p = normal_tangent_mirror_uv(d / "NormalTangentMirrorUV.glb", src if src.exists() else None)
        if p is not None:
            out["NormalTangentMirrorUV"] = p
    return out
