"""glTF KHR_materials_* PBR extensions and KHR_materials_variants -> benzin.scene.material_ext.

Every value is checked (type, range where the specification bounds it) and a bad one is an AssetError
naming the JSON pointer. Parameter names and defaults are the extensions' specifications.
"""

from __future__ import annotations

import math

from ..material_ext import (Anisotropy, Clearcoat, DiffuseTransmission, Iridescence, Sheen, Specular, Transmission,
                            Volume)
from .document import Document

PBR_EXTENSIONS = frozenset({
    "KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_specular", "KHR_materials_ior",
    "KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_iridescence",
    "KHR_materials_dispersion", "KHR_materials_variants", "KHR_materials_anisotropy",
    "KHR_materials_diffuse_transmission",
})


def _num(doc, obj, key, where, default, lo=-math.inf, hi=math.inf):
    v = float(doc.get(obj, key, where, "num", default))
    if not (lo <= v <= hi) or math.isnan(v):
        doc.fail(f"{where}/{key}", f"{key} {v} is outside [{lo}, {hi}]")
    return v


def parse_material_ext(doc: Document, m: dict, where: str, out, tex):
    """Fill ``out`` (a model.Material) from the material's extensions; ``tex(obj, key, base, scale_key)``
    reads a textureInfo (materials.py)."""
    ext = doc.extensions(m, where)
    base = where + "/extensions/"
    if isinstance(ext.get("KHR_materials_ior"), dict):
        e, w = ext["KHR_materials_ior"], base + "KHR_materials_ior"
        out.ior = _num(doc, e, "ior", w, 1.5, 0.0)
        if 0.0 < out.ior < 1.0:
            doc.fail(w + "/ior", f"ior {out.ior} must be 0 or at least 1")
    if isinstance(ext.get("KHR_materials_clearcoat"), dict):
        e, w = ext["KHR_materials_clearcoat"], base + "KHR_materials_clearcoat"
        out.clearcoat = Clearcoat(
            factor=_num(doc, e, "clearcoatFactor", w, 0.0, 0.0, 1.0), texture=tex(e, "clearcoatTexture", w),
            roughness=_num(doc, e, "clearcoatRoughnessFactor", w, 0.0, 0.0, 1.0),
            roughness_texture=tex(e, "clearcoatRoughnessTexture", w),
            normal_texture=tex(e, "clearcoatNormalTexture", w, "scale"))
    if isinstance(ext.get("KHR_materials_sheen"), dict):
        e, w = ext["KHR_materials_sheen"], base + "KHR_materials_sheen"
        color = doc.numbers(e, "sheenColorFactor", w, 3, (0.0, 0.0, 0.0))
        if min(color) < 0 or max(color) > 1:
            doc.fail(w + "/sheenColorFactor", f"sheenColorFactor {list(color)} is outside [0, 1]")
        out.sheen = Sheen(color=tuple(color), color_texture=tex(e, "sheenColorTexture", w),
                          roughness=_num(doc, e, "sheenRoughnessFactor", w, 0.0, 0.0, 1.0),
                          roughness_texture=tex(e, "sheenRoughnessTexture", w))
    if isinstance(ext.get("KHR_materials_specular"), dict):
        e, w = ext["KHR_materials_specular"], base + "KHR_materials_specular"
        color = doc.numbers(e, "specularColorFactor", w, 3, (1.0, 1.0, 1.0))
        if min(color) < 0:
            doc.fail(w + "/specularColorFactor", f"specularColorFactor {list(color)} is negative")
        out.specular = Specular(factor=_num(doc, e, "specularFactor", w, 1.0, 0.0, 1.0),
                                texture=tex(e, "specularTexture", w), color=tuple(color),
                                color_texture=tex(e, "specularColorTexture", w))
    if isinstance(ext.get("KHR_materials_transmission"), dict):
        e, w = ext["KHR_materials_transmission"], base + "KHR_materials_transmission"
        out.transmission = Transmission(factor=_num(doc, e, "transmissionFactor", w, 0.0, 0.0, 1.0),
                                        texture=tex(e, "transmissionTexture", w))
    # the volume is read under either transmission (the refraction, passes/transmission.py) or diffuse
    # transmission (its Beer-Lambert attenuation); alone it describes nothing (the extension's spec)
    under = out.transmission is not None or isinstance(ext.get("KHR_materials_diffuse_transmission"), dict)
    if isinstance(ext.get("KHR_materials_volume"), dict) and under:
        e, w = ext["KHR_materials_volume"], base + "KHR_materials_volume"
        color = doc.numbers(e, "attenuationColor", w, 3, (1.0, 1.0, 1.0))
        if min(color) < 0 or max(color) > 1:
            doc.fail(w + "/attenuationColor", f"attenuationColor {list(color)} is outside [0, 1]")
        dist = _num(doc, e, "attenuationDistance", w, math.inf)
        if not dist > 0:
            doc.fail(w + "/attenuationDistance", f"attenuationDistance {dist} must be positive")
        out.volume = Volume(thickness=_num(doc, e, "thicknessFactor", w, 0.0, 0.0),
                            thickness_texture=tex(e, "thicknessTexture", w), attenuation_distance=dist,
                            attenuation_color=tuple(color))
    if isinstance(ext.get("KHR_materials_dispersion"), dict):
        w = base + "KHR_materials_dispersion"
        out.dispersion = _num(doc, ext["KHR_materials_dispersion"], "dispersion", w, 0.0, 0.0)
    if isinstance(ext.get("KHR_materials_iridescence"), dict):
        e, w = ext["KHR_materials_iridescence"], base + "KHR_materials_iridescence"
        out.iridescence = Iridescence(
            factor=_num(doc, e, "iridescenceFactor", w, 0.0, 0.0, 1.0), texture=tex(e, "iridescenceTexture", w),
            ior=_num(doc, e, "iridescenceIor", w, 1.3, 1.0),
            thickness_min=_num(doc, e, "iridescenceThicknessMinimum", w, 100.0, 0.0),
            thickness_max=_num(doc, e, "iridescenceThicknessMaximum", w, 400.0, 0.0),
            thickness_texture=tex(e, "iridescenceThicknessTexture", w))
    if isinstance(ext.get("KHR_materials_anisotropy"), dict):
        e, w = ext["KHR_materials_anisotropy"], base + "KHR_materials_anisotropy"
        out.anisotropy = Anisotropy(strength=_num(doc, e, "anisotropyStrength", w, 0.0, 0.0, 1.0),
                                    rotation=_num(doc, e, "anisotropyRotation", w, 0.0),
                                    texture=tex(e, "anisotropyTexture", w))
    if isinstance(ext.get("KHR_materials_diffuse_transmission"), dict):
        e, w = ext["KHR_materials_diffuse_transmission"], base + "KHR_materials_diffuse_transmission"
        color = doc.numbers(e, "diffuseTransmissionColorFactor", w, 3, (1.0, 1.0, 1.0))
        if min(color) < 0 or max(color) > 1:
            doc.fail(w + "/diffuseTransmissionColorFactor", f"diffuseTransmissionColorFactor {list(color)} is "
                     "outside [0, 1]")
        out.diffuse_transmission = DiffuseTransmission(
            factor=_num(doc, e, "diffuseTransmissionFactor", w, 0.0, 0.0, 1.0),
            texture=tex(e, "diffuseTransmissionTexture", w), color=tuple(color),
            color_texture=tex(e, "diffuseTransmissionColorTexture", w))


def parse_variant_names(doc: Document) -> list:
    """The file's KHR_materials_variants names (top-level ``variants``)."""
    top = doc.extensions(doc.gltf, "").get("KHR_materials_variants")
    if not isinstance(top, dict):
        return []
    where = "/extensions/KHR_materials_variants"
    names = []
    for i, v in enumerate(doc.get(top, "variants", where, "list", [])):
        if not isinstance(v, dict):
            doc.fail(f"{where}/variants/{i}", "expected an object")
        names.append(doc.get(v, "name", f"{where}/variants/{i}", "str", f"variant{i}"))
    return names


def parse_primitive_variants(doc: Document, prim: dict, pw: str, default: int, count: int) -> dict | None:
    """A primitive's ``{variant index: material index, -1: default}``, or None without mappings."""
    e = doc.extensions(prim, pw).get("KHR_materials_variants")
    if not isinstance(e, dict):
        return None
    w = pw + "/extensions/KHR_materials_variants"
    out = {-1: default}
    for i, mp in enumerate(doc.get(e, "mappings", w, "list", [])):
        mw = f"{w}/mappings/{i}"
        if not isinstance(mp, dict):
            doc.fail(mw, "expected an object")
        material = doc.ref(mp, "material", mw, "materials", required=True)
        for j, v in enumerate(doc.get(mp, "variants", mw, "list")):
            if not isinstance(v, int) or isinstance(v, bool) or not 0 <= v < count:
                doc.fail(f"{mw}/variants/{j}", f"variant {v!r} is not one of the file's {count} variants")
            out[v] = material
    return out
