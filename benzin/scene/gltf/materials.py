"""glTF materials, textures and samplers -> model.Material / TextureRef / Sampler.

KHR_texture_transform matrix (extension spec): uv' = T · R · S · [u, v, 1] with
T = [[1,0,ox],[0,1,oy],[0,0,1]], R = [[cos r, sin r, 0],[-sin r, cos r, 0],[0,0,1]],
S = diag(sx, sy, 1).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..limits import FLOAT32_MAX
from ..model import Material, Sampler, TextureRef
from .document import Document
from .image_sources import texture_source
from .material_ext import parse_material_ext

WRAP = {10497: "repeat", 33071: "clamp-to-edge", 33648: "mirror-repeat"}
MAG = {9728: "nearest", 9729: "linear"}
# minFilter -> (min filter, mipmap filter, use mipmaps)
MIN = {
    9728: ("nearest", "nearest", False),
    9729: ("linear", "nearest", False),
    9984: ("nearest", "nearest", True),  # NEAREST_MIPMAP_NEAREST
    9985: ("linear", "nearest", True),  # LINEAR_MIPMAP_NEAREST
    9986: ("nearest", "linear", True),  # NEAREST_MIPMAP_LINEAR
    9987: ("linear", "linear", True),  # LINEAR_MIPMAP_LINEAR
}


def texture_transform_matrix(offset=(0.0, 0.0), rotation=0.0, scale=(1.0, 1.0)) -> np.ndarray:
    c, s = math.cos(rotation), math.sin(rotation)
    t = np.array([[1, 0, offset[0]], [0, 1, offset[1]], [0, 0, 1]], dtype=np.float64)
    r = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]], dtype=np.float64)
    sc = np.diag([scale[0], scale[1], 1.0])
    return t @ r @ sc


def parse_sampler(doc: Document, index: int) -> Sampler:
    where = f"/samplers/{index}"
    s = doc.array("samplers")[index]

    def enum(key, table, default):
        v = doc.get(s, key, where, "int", None)
        if v is None:
            return default
        if v not in table:
            doc.fail(f"{where}/{key}", f"unknown {key} value {v}")
        return table[v]

    out = Sampler(wrap_s=enum("wrapS", WRAP, "repeat"), wrap_t=enum("wrapT", WRAP, "repeat"),
                  mag_filter=enum("magFilter", MAG, "linear"))
    out.min_filter, out.mipmap_filter, out.use_mipmaps = enum("minFilter", MIN, ("linear", "linear", True))
    return out


def _texture_ref(doc: Document, info: dict, where: str, scale_key: str | None) -> TextureRef | None:
    tex_index = doc.ref(info, "index", where, "textures", required=True)
    tp = f"/textures/{tex_index}"
    tex = doc.array("textures")[tex_index]
    source = texture_source(doc, tex, tp)
    if source is None:
        warnings.warn(f"{doc.path}: {tp} has no core 'source' image (only extension images?); texture ignored",
                      stacklevel=2)
        return None
    sampler = doc.ref(tex, "sampler", tp, "samplers")
    texcoord = doc.get(info, "texCoord", where, "uint", 0)
    ref = TextureRef(image=source, sampler=-1 if sampler is None else sampler, texcoord=texcoord)
    if scale_key:
        ref.scale = float(doc.get(info, scale_key, where, "num", 1.0))
        if scale_key == "strength":  # occlusionTexture.strength is in [0, 1]; normalTexture.scale is free
            ref.scale = doc.clamped(ref.scale, 0.0, 1.0, f"{where}/strength")
    ext = doc.extensions(info, where).get("KHR_texture_transform")
    if isinstance(ext, dict):
        ep = f"{where}/extensions/KHR_texture_transform"
        off = doc.numbers(ext, "offset", ep, 2, (0.0, 0.0))
        rot = float(doc.get(ext, "rotation", ep, "num", 0.0))
        sc = doc.numbers(ext, "scale", ep, 2, (1.0, 1.0))
        ref.transform = texture_transform_matrix(off, rot, sc)
        ref.texcoord = doc.get(ext, "texCoord", ep, "uint", ref.texcoord)
    if ref.texcoord > 1:
        warnings.warn(f"{doc.path}: {where} uses TEXCOORD_{ref.texcoord}; only 0 and 1 are supported, using 0",
                      stacklevel=2)
        ref.texcoord = 0
    return ref


def parse_material(doc: Document, index: int) -> Material:
    where = f"/materials/{index}"
    m = doc.array("materials")[index]
    out = Material(name=doc.get(m, "name", where, "str", f"material{index}"))
    pbr = doc.get(m, "pbrMetallicRoughness", where, "dict", {})
    pp = where + "/pbrMetallicRoughness"
    bc = doc.numbers(pbr, "baseColorFactor", pp, 4, (1.0, 1.0, 1.0, 1.0))
    out.base_color_factor = tuple(doc.clamped(c, 0.0, 1.0, f"{pp}/baseColorFactor/{i}") for i, c in enumerate(bc))
    for key, attr in (("metallicFactor", "metallic_factor"), ("roughnessFactor", "roughness_factor")):
        setattr(out, attr, doc.clamped(float(doc.get(pbr, key, pp, "num", 1.0)), 0.0, 1.0, f"{pp}/{key}"))

    def tex(obj, key, base, scale_key=None):
        info = doc.get(obj, key, base, "dict", None)
        return None if info is None else _texture_ref(doc, info, f"{base}/{key}", scale_key)

    out.base_color_texture = tex(pbr, "baseColorTexture", pp)
    out.metallic_roughness_texture = tex(pbr, "metallicRoughnessTexture", pp)
    out.normal_texture = tex(m, "normalTexture", where, "scale")
    out.occlusion_texture = tex(m, "occlusionTexture", where, "strength")
    out.emissive_texture = tex(m, "emissiveTexture", where)
    ef = doc.numbers(m, "emissiveFactor", where, 3, (0.0, 0.0, 0.0))
    out.emissive_factor = tuple(doc.clamped(c, 0.0, 1.0, f"{where}/emissiveFactor/{i}") for i, c in enumerate(ef))
    mode = doc.get(m, "alphaMode", where, "str", "OPAQUE")
    if mode not in ("OPAQUE", "MASK", "BLEND"):
        doc.fail(where + "/alphaMode", f"unknown alphaMode {mode!r}")
    out.alpha_mode = mode
    out.alpha_cutoff = doc.clamped(float(doc.get(m, "alphaCutoff", where, "num", 0.5)), 0.0, FLOAT32_MAX,
                                   where + "/alphaCutoff")
    out.double_sided = doc.get(m, "doubleSided", where, "bool", False)
    ext = doc.extensions(m, where)
    es = ext.get("KHR_materials_emissive_strength")
    if isinstance(es, dict):
        ep = where + "/extensions/KHR_materials_emissive_strength"
        out.emissive_strength = doc.clamped(float(doc.get(es, "emissiveStrength", ep, "num", 1.0)), 0.0, FLOAT32_MAX,
                                            ep + "/emissiveStrength")
    if "KHR_materials_unlit" in ext:
        out.unlit = True
    parse_material_ext(doc, m, where, out, tex)
    return out
