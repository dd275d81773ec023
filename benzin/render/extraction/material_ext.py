"""GPU rows of the material extensions (gpu_structs.MATERIAL_EXT), parallel to the material table.

A material without extensions gets the zero row (flags 0): shaders read the row only where a scene's
permutation has a MATERIAL_EXT / TRANSMISSION define. Texture ids come from the table's own upload
(sRGB pools for sheen and specular colour, linear for the rest); sampler and texcoord bits and
KHR_texture_transform rows are packed as for the core slots (materials.py).
"""

from __future__ import annotations

import math

import numpy as np

from ...scene.material_ext import EXT_SLOTS, ext_texture_refs
from ..gpu_structs import EXT_FLAGS, MATERIAL_EXT, NO_TEXTURE


def ext_slot_srgb() -> list:
    return [srgb for _, _, srgb in EXT_SLOTS]


def ext_record(mat, ids, sampler_bits, uv_rows):
    """The MATERIAL_EXT row of ``mat``; ``ids`` are the texture ids of its EXT_SLOTS, ``sampler_bits(refs)``
    and ``uv_rows(ref)`` the core packers (materials.py)."""
    r = MATERIAL_EXT.zeros()
    refs = ext_texture_refs(mat)
    flags = 0
    cc, sh, sp, tr, vo, ir = mat.clearcoat, mat.sheen, mat.specular, mat.transmission, mat.volume, mat.iridescence
    for name, ext in (("CLEARCOAT", cc), ("SHEEN", sh), ("SPECULAR", sp), ("TRANSMISSION", tr),
                      ("VOLUME", vo if tr is not None or mat.diffuse_transmission is not None else None),
                      ("IRIDESCENCE", ir),
                      ("ANISOTROPY", mat.anisotropy), ("DIFFUSE_TRANSMISSION", mat.diffuse_transmission)):
        if ext is not None and not mat.unlit:
            flags |= EXT_FLAGS[name]
    if vo is not None and tr is not None and mat.dispersion > 0:  # (dispersion bends transmitted light only)
        flags |= EXT_FLAGS["DISPERSION"]
    uv1 = sum(1 << i for i, ref in enumerate(refs) if ref is not None and ref.texcoord == 1)
    bits = [sampler_bits(refs[i:i + 5]) for i in (0, 5, 10)]
    r["info"] = (flags, uv1, bits[0], bits[1])
    r["info2"] = (bits[2], 0, 0, 0)
    ids = list(ids) + [NO_TEXTURE] * (16 - len(ids))
    r["tex"] = np.asarray(ids, np.uint32).reshape(4, 4)
    ior = mat.ior
    f0 = ((ior - 1) / (ior + 1)) ** 2 if ior > 0 else 1.0  # ior 0: the spec's "infinite" ior, a full mirror
    if cc is not None:
        r["clearcoat"] = (cc.factor, cc.roughness, cc.normal_texture.scale if cc.normal_texture else 1.0, f0)
    if sh is not None:
        r["sheen"] = (*sh.color, sh.roughness)
    r["specular"] = (*sp.color, sp.factor) if sp is not None else (1.0, 1.0, 1.0, 1.0)
    r["ior"] = (ior, f0, mat.dispersion, 0.0)
    if tr is not None or vo is not None:  # a volume without transmission: diffuse transmission's attenuation
        dist = vo.attenuation_distance if vo is not None else math.inf
        r["transmission"] = (tr.factor if tr is not None else 0.0, vo.thickness if vo is not None else 0.0,
                             0.0 if math.isinf(dist) else dist, 0)
        r["attenuation"] = (*(vo.attenuation_color if vo is not None else (1.0, 1.0, 1.0)), 0.0)
    if ir is not None:
        r["iridescence"] = (ir.factor, ir.ior, ir.thickness_min, ir.thickness_max)
    if mat.anisotropy is not None:
        an = mat.anisotropy
        r["anisotropy"] = (math.cos(an.rotation), math.sin(an.rotation), an.strength, 0.0)
    if mat.diffuse_transmission is not None:
        dt = mat.diffuse_transmission
        r["diffuse_transmission"] = (*dt.color, dt.factor)
    for i, ref in enumerate(refs):
        r["xuv"][2 * i: 2 * i + 2] = uv_rows(ref)
    return r


def ext_table(rows) -> np.ndarray:
    """The stacked rows as bytes for the storage buffer (at least one row)."""
    table = np.stack(rows) if rows else np.array([MATERIAL_EXT.zeros()])
    return table.view(np.uint8).reshape(-1)
