"""Spec test models of the PBR extensions (KHR_materials_*), for the oracle comparison and the tests.

Rows of spheres (radius 0.4, 1 unit apart), each a parameter sweep of one extension written from its
specification; the Khronos sample assets for these extensions are not needed:

- ``ClearcoatTest``: a rough red base under a coat of factor 0 / 0.5 / 1 and roughness 0.1 / 0.4, a coat
  whose factor comes from a striped texture, and one with a bumpy clearcoat normal texture.
- ``SheenTest``: a dark base with sheen colour (1, 0.2, 0.2) / (0.2, 1, 0.2) of roughness 0.25 / 0.5 / 1,
  and one whose sheen colour comes from a texture.
- ``SpecularIorTest``: KHR_materials_specular factor 0 / 0.5 / 1 and a tinted specular colour, then
  KHR_materials_ior 1.0 (no reflection) / 1.5 / 2.5 on a dark rough base.
- ``TransmissionTest``: glass spheres (transmission 1 / 0.5, roughness 0 / 0.3, tinted) before an opaque
  textured backdrop, one with KHR_materials_volume (thickness, attenuation).
- ``IridescenceTest``: thin films of 200 / 400 / 800 nm (ior 1.3) on a dark dielectric and on a metal.
- ``AnisotropyTest``: KHR_materials_anisotropy strength 0 / 0.4 / 0.8 / 1 on a dielectric, then rotation
  0 / 45 / 90 degrees and a direction + strength texture on a metal (the uv spheres' tangents: +u).
- ``DiffuseTransmissionTest``: diffuse transmission factor 0 / 0.5 / 1 (green transmitted colour) on a red
  base, rough and smooth, lit from behind by the sun (``SETUP_LIGHTS``) and from the front by the point light.
- ``DiffuseTransmissionVolumeTest``: diffuse transmission 1 through KHR_materials_volume (thin-walled, and
  thickness 0.4 at attenuation distance 0.8 / 0.2), the lower row at node scale 1.25; lit as the above.
- ``VariantsTest``: one sphere with KHR_materials_variants "red" / "green" / "blue" mappings.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .gltf_write import GltfBuilder


def _row(b, mats, y=0.0, spacing=1.0, sphere=None):
    from ..scene.primitives import uv_sphere

    sphere = sphere if sphere is not None else uv_sphere(0.4, 32, 64)
    x0 = -(len(mats) - 1) * spacing / 2
    for i, m in enumerate(mats):
        b.node(b.mesh(sphere, m), (x0 + i * spacing, y, 0.0))


def _stripes(n=64, k=8) -> np.ndarray:
    v = ((np.arange(n)[None, :] * k // n) % 2).astype(np.uint8) * 255
    v = np.repeat(v, n, 0)
    return np.dstack([v, v, v, np.full_like(v, 255)])


def _bumps(n=64, k=6) -> np.ndarray:
    """A tangent-space normal map of sinusoidal bumps along u."""
    u = (np.arange(n) + 0.5) / n
    nx = 0.6 * np.sin(2 * np.pi * k * u)[None, :].repeat(n, 0)
    nz = np.sqrt(1 - nx * nx)
    img = np.dstack([nx * 0.5 + 0.5, np.full_like(nx, 0.5), nz * 0.5 + 0.5])
    return np.dstack([np.round(img * 255).astype(np.uint8), np.full((n, n), 255, np.uint8)])


def _pbr(color, metallic=0.0, roughness=0.6):
    return {"baseColorFactor": list(color) + [1.0], "metallicFactor": metallic, "roughnessFactor": roughness}


def clearcoat_test(path) -> Path:
    b = GltfBuilder("benzin oracle_ext_models")
    b.extensions |= {"KHR_materials_clearcoat"}
    cc = "KHR_materials_clearcoat"
    base = _pbr((0.6, 0.05, 0.05))
    mats = [b.material({"pbrMetallicRoughness": base, "extensions": {cc: {"clearcoatFactor": f,
                                                                          "clearcoatRoughnessFactor": r}}})
            for f, r in ((0.0, 0.1), (0.5, 0.1), (1.0, 0.1), (1.0, 0.4))]
    _row(b, mats, 0.5)
    stripes, bumps = b.texture(_stripes()), b.texture(_bumps())
    tex = [b.material({"pbrMetallicRoughness": base, "extensions": {cc: {
        "clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.15, "clearcoatTexture": {"index": stripes}}}}),
           b.material({"pbrMetallicRoughness": base, "extensions": {cc: {
               "clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.15,
               "clearcoatNormalTexture": {"index": bumps, "scale": 1.0}}}})]
    _row(b, tex, -0.5)
    return b.write(path)


def sheen_test(path) -> Path:
    b = GltfBuilder("benzin oracle_ext_models")
    sh = "KHR_materials_sheen"
    b.extensions |= {sh}
    base = _pbr((0.05, 0.05, 0.08), roughness=0.8)
    mats = []
    for color in ((1.0, 0.2, 0.2), (0.2, 1.0, 0.2)):
        for r in (0.25, 0.5, 1.0):
            mats.append(b.material({"pbrMetallicRoughness": base,
                                    "extensions": {sh: {"sheenColorFactor": list(color), "sheenRoughnessFactor": r}}}))
    _row(b, mats[:3], 0.5)
    _row(b, mats[3:], -0.5)
    return b.write(path)


def specular_ior_test(path) -> Path:
    b = GltfBuilder("benzin oracle_ext_models")
    sp, ior = "KHR_materials_specular", "KHR_materials_ior"
    b.extensions |= {sp, ior}
    base = _pbr((0.1, 0.1, 0.1), roughness=0.3)
    mats = [b.material({"pbrMetallicRoughness": base, "extensions": {sp: {"specularFactor": f}}})
            for f in (0.0, 0.5, 1.0)]
    mats.append(b.material({"pbrMetallicRoughness": base, "extensions": {
        sp: {"specularFactor": 1.0, "specularColorFactor": [1.0, 0.5, 0.2]}}}))
    _row(b, mats, 0.5)
    _row(b, [b.material({"pbrMetallicRoughness": base, "extensions": {ior: {"ior": v}}}) for v in (1.0, 1.5, 2.5)],
         -0.5)
    return b.write(path)


def transmission_test(path) -> Path:
    from ..scene.primitives import quad

    b = GltfBuilder("benzin oracle_ext_models")
    tr, vol = "KHR_materials_transmission", "KHR_materials_volume"
    b.extensions |= {tr, vol}
    checker = ((np.arange(16)[:, None] // 2 + np.arange(16)[None, :] // 2) % 2).astype(np.uint8)
    img = np.dstack([checker * 200 + 30, checker * 120 + 60, 220 - checker * 180, np.full_like(checker, 255)])
    back = b.material({"pbrMetallicRoughness": {"baseColorTexture": {"index": b.texture(img.astype(np.uint8),
                                                                                        mag="nearest")},
                                                "metallicFactor": 0.0, "roughnessFactor": 1.0},
                       "emissiveFactor": [0.4, 0.4, 0.4],
                       "emissiveTexture": {"index": len(b.g.textures) - 1}})
    b.node(b.mesh(quad(4.0, plane="xy"), back), (0.0, 0.0, -1.0))
    glass = []
    for t, r, color, volume in ((1.0, 0.0, (1, 1, 1), None), (0.5, 0.0, (1, 1, 1), None),
                                (1.0, 0.3, (1, 1, 1), None), (1.0, 0.0, (0.5, 0.9, 0.5), None),
                                (1.0, 0.0, (1, 1, 1), {"thicknessFactor": 0.8, "attenuationDistance": 0.5,
                                                       "attenuationColor": [0.9, 0.5, 0.2]})):
        ext = {tr: {"transmissionFactor": t}}
        if volume is not None:
            ext[vol] = volume
        glass.append(b.material({"pbrMetallicRoughness": _pbr(color, roughness=r), "extensions": ext}))
    _row(b, glass, 0.0, spacing=0.9)
    return b.write(path)


def iridescence_test(path) -> Path:
    b = GltfBuilder("benzin oracle_ext_models")
    ir = "KHR_materials_iridescence"
    b.extensions |= {ir}
    for y, base in ((0.5, _pbr((0.05, 0.05, 0.05), roughness=0.3)), (-0.5, _pbr((0.8, 0.8, 0.8), 1.0, 0.3))):
        _row(b, [b.material({"pbrMetallicRoughness": base, "extensions": {ir: {
            "iridescenceFactor": 1.0, "iridescenceIor": 1.3, "iridescenceThicknessMaximum": t}}})
            for t in (200.0, 400.0, 800.0)], y)
    return b.write(path)


def _swirl(n=64) -> np.ndarray:
    """An anisotropy texture: RG the direction turning by 180 degrees across u, B the strength rising along v."""
    u = (np.arange(n) + 0.5) / n
    a = np.pi * u[None, :].repeat(n, 0)
    strength = ((np.arange(n) + 0.5) / n)[:, None].repeat(n, 1)
    img = np.dstack([np.cos(a) * 0.5 + 0.5, np.sin(a) * 0.5 + 0.5, strength])
    return np.dstack([np.round(img * 255).astype(np.uint8), np.full((n, n), 255, np.uint8)])


def anisotropy_test(path) -> Path:
    b = GltfBuilder("benzin oracle_ext_models")
    an = "KHR_materials_anisotropy"
    b.extensions |= {an}
    base = _pbr((0.5, 0.05, 0.05), roughness=0.3)
    _row(b, [b.material({"pbrMetallicRoughness": base, "extensions": {an: {"anisotropyStrength": s}}})
             for s in (0.0, 0.4, 0.8, 1.0)], 0.5)
    metal = _pbr((0.9, 0.9, 0.9), 1.0, 0.3)
    mats = [b.material({"pbrMetallicRoughness": metal, "extensions": {an: {
        "anisotropyStrength": 0.8, "anisotropyRotation": r}}}) for r in (0.0, np.pi / 4, np.pi / 2)]
    mats.append(b.material({"pbrMetallicRoughness": metal, "extensions": {an: {
        "anisotropyStrength": 1.0, "anisotropyTexture": {"index": b.texture(_swirl(), wrap="clamp")}}}}))
    _row(b, mats, -0.5)
    return b.write(path)


def diffuse_transmission_test(path) -> Path:
    b = GltfBuilder("benzin oracle_ext_models")
    dt = "KHR_materials_diffuse_transmission"
    b.extensions |= {dt}
    for y, rough in ((0.5, 0.7), (-0.5, 0.25)):
        base = _pbr((0.8, 0.2, 0.1), roughness=rough)
        _row(b, [b.material({"pbrMetallicRoughness": base, "extensions": {dt: {
            "diffuseTransmissionFactor": f, "diffuseTransmissionColorFactor": [0.2, 0.9, 0.3]}}})
            for f in (0.0, 0.5, 1.0)], y)
    return b.write(path)


def diffuse_transmission_volume_test(path) -> Path:
    """Diffuse transmission through a volume: white transmitted colour, attenuation colour (0.9, 0.5, 0.2),
    thickness 0 (thin-walled: none) / 0.4 / 0.4 at attenuation distance 0.8 / 0.8 / 0.2; the lower row the
    same spheres at scale 1.25 (the thickness is in the mesh's space)."""
    from ..scene.primitives import uv_sphere

    b = GltfBuilder("benzin oracle_ext_models")
    dt, vo = "KHR_materials_diffuse_transmission", "KHR_materials_volume"
    b.extensions |= {dt, vo}
    mats = [b.material({"pbrMetallicRoughness": _pbr((0.8, 0.2, 0.1), roughness=0.7), "extensions": {
        dt: {"diffuseTransmissionFactor": 1.0, "diffuseTransmissionColorFactor": [0.9, 0.9, 0.9]},
        vo: {"thicknessFactor": t, "attenuationDistance": d, "attenuationColor": [0.9, 0.5, 0.2]}}})
        for t, d in ((0.0, 0.8), (0.4, 0.8), (0.4, 0.2))]
    _row(b, mats, 0.55)
    sphere = uv_sphere(0.4, 32, 64)
    for i, m in enumerate(mats):
        node = b.node(b.mesh(sphere, m), (i - 1.0, -0.55, 0.0))
        b.g.nodes[node].scale = [1.25, 1.25, 1.25]
    return b.write(path)


def variants_test(path) -> Path:
    """One sphere, default grey; variants red / green / blue map its primitive to other materials."""
    from ..scene.primitives import uv_sphere

    b = GltfBuilder("benzin oracle_ext_models")
    v = "KHR_materials_variants"
    b.extensions |= {v}
    grey = b.material({"pbrMetallicRoughness": _pbr((0.5, 0.5, 0.5))})
    colors = [b.material({"pbrMetallicRoughness": _pbr(c)}) for c in ((0.8, 0.1, 0.1), (0.1, 0.8, 0.1),
                                                                      (0.1, 0.1, 0.8))]
    mesh = b.mesh(uv_sphere(0.5, 16, 32), grey)
    b.node(mesh)
    b.g.meshes[mesh].primitives[0].extensions = {v: {"mappings": [
        {"material": m, "variants": [i]} for i, m in enumerate(colors)]}}
    b.g.extensions = {v: {"variants": [{"name": n} for n in ("red", "green", "blue")]}}
    return b.write(path)


EXT_MODELS = {
    "ClearcoatTest": clearcoat_test,
    "SheenTest": sheen_test,
    "SpecularIorTest": specular_ior_test,
    "TransmissionTest": transmission_test,
    "IridescenceTest": iridescence_test,
    "AnisotropyTest": anisotropy_test,
    "DiffuseTransmissionTest": diffuse_transmission_test,
    "DiffuseTransmissionVolumeTest": diffuse_transmission_volume_test,
}
# Models whose setup replaces framing()'s sun (oracle.py): diffuse transmission needs light from behind
# (the sun travels towards the camera, from above); the point light stays in front.
SETUP_SUN = {"DiffuseTransmissionTest": {"type": "directional", "color": [1.0, 1.0, 1.0], "intensity": 3.0,
                                         "direction": [0.3, -0.4, 1.0]}}
SETUP_SUN["DiffuseTransmissionVolumeTest"] = SETUP_SUN["DiffuseTransmissionTest"]
# Models whose reference image needs the oracle's environment LUTs loaded (its transmission and sheen
# shaders sample them even without IBL; ../shared/oracle/README.md).
NEEDS_ENV_LUTS = {"SheenTest", "TransmissionTest"}


def gradient_sky(h: int = 32, w: int = 64) -> np.ndarray:
    """(h, w, 3) float32 equirect of a sky that depends on the height y only (warm above, dim blue below), so
    the reference renderer's environment rotation (90 degrees about +y) and benzin's agree without a turn."""
    y = np.cos((np.arange(h) + 0.5) / h * np.pi)[:, None, None]  # row 0 is +y (docs/environment.md)
    t = (1 + y) / 2
    rgb = np.array([1.0, 0.75, 0.45]) * (0.08 + 1.2 * t ** 3) + np.array([0.05, 0.1, 0.25]) * (1 - t)
    return np.broadcast_to(rgb, (h, w, 3)).astype(np.float32)


# Environment cases: a model lit by an environment alone (no punctual light), reference name -> (model,
# environment image, image size). The reference renderer prefilters the environment on SwiftShader for
# ~12 minutes, whatever the image size; 64^2 keeps benzin's side of the test small.
ENV_CASES = {"SheenEnvTest": ("SheenTest", gradient_sky, 64)}
