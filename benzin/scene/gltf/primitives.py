"""glTF mesh primitives -> model.Primitive (indexed triangle, line or point lists, float32 attributes).

- modes (spec 3.7.2.1): TRIANGLES (4), LINES (1) and POINTS (0) as they are; TRIANGLE_STRIP (5) and
  TRIANGLE_FAN (6) become triangle lists, LINE_STRIP (3) and LINE_LOOP (2) line lists
  (benzin.scene.topology);
- non-indexed primitives get indices 0..N-1;
- triangles without NORMAL -> flat normals (the spec requires it), which means un-welding the
  vertices; points and lines without NORMAL keep none (the model contract: drawn unlit);
- missing TANGENT with a normal map on triangles -> generated (see benzin.scene.tangents).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..model import INDICES_PER_ELEMENT, MODE_LINES, MODE_POINTS, MODE_TRIANGLES, Mesh, Primitive
from ..tangents import generate_tangents
from ..topology import fan_to_list, flat_normals, loop_to_lines, strip_to_lines, strip_to_list
from .accessors import normalize_ints, read_accessor, read_float, read_indices
from .container import load_buffer_view
from .document import Document
from .influences import read_influences, read_morph_targets
from .material_ext import parse_primitive_variants
from .mesh_compression import draco_attributes

FLOAT = (5126,)
QUANT_SIGNED = (5120, 5122)
QUANT_ANY = (5120, 5121, 5122, 5123)
MODE_NAMES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES", 5: "TRIANGLE_STRIP",
              6: "TRIANGLE_FAN"}
# glTF mode -> (model mode, conversion of the index sequence to that mode's list, or None)
MODE_LISTS = {
    0: (MODE_POINTS, None), 1: (MODE_LINES, None), 2: (MODE_LINES, loop_to_lines), 3: (MODE_LINES, strip_to_lines),
    4: (MODE_TRIANGLES, None), 5: (MODE_TRIANGLES, strip_to_list), 6: (MODE_TRIANGLES, fan_to_list),
}


def parse_mesh(doc: Document, index: int, materials: list, quantized: bool, variants: int = 0) -> tuple:
    """-> (Mesh, number of primitives whose tangents were generated)."""
    where = f"/meshes/{index}"
    m = doc.array("meshes")[index]
    prims = doc.get(m, "primitives", where, "list")
    out = []
    generated = 0
    for pi, prim in enumerate(prims):
        pw = f"{where}/primitives/{pi}"
        if not isinstance(prim, dict):
            doc.fail(pw, "expected an object")
        p, gen = _parse_primitive(doc, prim, pw, materials, quantized)
        if p is not None:
            p.variants = parse_primitive_variants(doc, prim, pw, p.material, variants)
            out.append(p)
            generated += gen
    return Mesh(name=doc.get(m, "name", where, "str", f"mesh{index}"), primitives=out), generated


def _read_attr(doc, attrs, name, pw, types, ctypes, draco=None):
    acc = attrs.get(name)
    if acc is None:
        return None
    if draco is not None and name in draco:  # decoded (and de-quantized) by Draco
        a = draco[name]
        return normalize_ints(a, {np.uint8: 5121, np.uint16: 5123}[a.dtype.type]) if a.dtype.kind == "u" \
            else np.ascontiguousarray(a, np.float32)
    doc.item("accessors", acc, f"{pw}/attributes/{name}")
    a = read_float(doc, acc, f"{pw}/attributes/{name}", types, ctypes)
    key = ("finite", acc)
    if key not in doc.cache:  # NaN/Inf in any attribute would spread through shading (black or NaN pixels)
        bad = ~np.isfinite(a)
        if bad.any():
            doc.fail(f"/accessors/{acc}", f"{name} contains NaN/Inf (first at vertex {int(np.argwhere(bad)[0][0])})")
        doc.cache[key] = True
    return a



def _tangent_frame_uv(mat) -> int | None:
    """The texcoord set whose tangent frame a material needs (a normal map's, KHR_materials_anisotropy's
    direction: its texture's set, else 0), or None when it needs none."""
    if mat is None:
        return None
    if mat.normal_texture is not None:
        return mat.normal_texture.texcoord
    if mat.anisotropy is not None:
        return mat.anisotropy.texture.texcoord if mat.anisotropy.texture is not None else 0
    return None

def _parse_primitive(doc, prim, pw, materials, quantized):
    mode = doc.get(prim, "mode", pw, "int", 4)
    if mode not in MODE_NAMES:
        doc.fail(pw + "/mode", f"unknown primitive mode {mode}")
    kind, to_list = MODE_LISTS[mode]
    attrs = doc.get(prim, "attributes", pw, "dict")
    if "POSITION" not in attrs:
        warnings.warn(f"{doc.path}: {pw} has no POSITION attribute; skipped", stacklevel=3)
        return None, 0
    # KHR_mesh_quantization widens the allowed component types; the node transform carries the
    # de-quantization scale/offset, so plain ints are simply cast to float here.
    pos_ct = FLOAT + (QUANT_ANY if quantized else ())
    nrm_ct = FLOAT + (QUANT_SIGNED if quantized else ())
    uv_ct = FLOAT + (5121, 5123) + (QUANT_ANY if quantized else ())
    decoded = draco_attributes(doc, prim, pw, load_buffer_view)
    draco, draco_idx = decoded if decoded is not None else (None, None)

    def _attr(doc_, attrs_, name, pw_, types, ctypes):
        return _read_attr(doc_, attrs_, name, pw_, types, ctypes, draco)

    pos = _attr(doc, attrs, "POSITION", pw, ("VEC3",), pos_ct)
    n = len(pos)
    normals = _attr(doc, attrs, "NORMAL", pw, ("VEC3",), nrm_ct)
    tangents = _attr(doc, attrs, "TANGENT", pw, ("VEC4",), nrm_ct)
    uv0 = _attr(doc, attrs, "TEXCOORD_0", pw, ("VEC2",), uv_ct)
    uv1 = _attr(doc, attrs, "TEXCOORD_1", pw, ("VEC2",), uv_ct)
    colors = _attr(doc, attrs, "COLOR_0", pw, ("VEC3", "VEC4"), FLOAT + (5121, 5123))
    if colors is not None and (draco is None or "COLOR_0" not in draco):
        ca = doc.array("accessors")[attrs["COLOR_0"]]
        if ca["componentType"] != 5126 and not ca.get("normalized", False):
            # COLOR_0 integers must be normalized per spec; treat them so rather than as 0..255 floats
            colors = normalize_ints(read_accessor(doc, attrs["COLOR_0"], pw)[0], ca["componentType"])
        if colors.shape[1] == 3:
            colors = np.c_[colors, np.ones((len(colors), 1), np.float32)]
    for name, arr in (("NORMAL", normals), ("TANGENT", tangents), ("TEXCOORD_0", uv0), ("TEXCOORD_1", uv1),
                      ("COLOR_0", colors)):
        if arr is not None and len(arr) != n:
            doc.fail(f"{pw}/attributes/{name}", f"{name} has {len(arr)} elements but POSITION has {n}")
    joints, joint_weights = read_influences(doc, attrs, pw, n)
    morph = read_morph_targets(doc, prim, pw, n, quantized)
    ind_acc = doc.get(prim, "indices", pw, "int", None)
    if draco_idx is not None:
        idx = draco_idx
        if idx.size and int(idx.max()) >= n:
            doc.fail(pw + "/extensions/KHR_draco_mesh_compression", f"Draco index {int(idx.max())} >= {n} vertices")
    elif ind_acc is not None:
        doc.item("accessors", ind_acc, pw + "/indices")
        idx = read_indices(doc, ind_acc, pw + "/indices")
        if idx.size and int(idx.max()) >= n:
            doc.fail(f"/accessors/{ind_acc}",
                     f"index {int(idx.max())} is past the vertex count {n} (referenced by {pw}/indices)")
    else:
        doc.budget.charge(n * 4, pw, "indices of a non-indexed primitive")
        idx = np.arange(n, dtype=np.uint32)
    per = INDICES_PER_ELEMENT[kind]
    if to_list is not None:
        doc.budget.charge(max(len(idx) - 1, 0) * 12 * 3, pw, "converting a strip, fan or loop to a list")
        idx = to_list(idx)
    elif len(idx) % per:
        warnings.warn(f"{doc.path}: {pw} has {len(idx)} indices, not a multiple of {per}; trailing ones dropped",
                      stacklevel=3)
        idx = idx[: len(idx) - len(idx) % per]
    if len(idx) == 0 and kind == MODE_TRIANGLES:
        # e.g. fewer than 3 vertices: nothing to draw, and un-welding would leave no vertex to take
        # bounds of (inspect and render crashed); empty point and line lists keep their vertices
        warnings.warn(f"{doc.path}: {pw} has no complete triangle; skipped", stacklevel=3)
        return None, 0
    material = doc.ref(prim, "material", pw, "materials")
    material = -1 if material is None else material
    flat = normals is None and kind == MODE_TRIANGLES
    if flat:
        # flat shading needs one vertex per triangle corner: un-weld every attribute
        per_vertex = sum(a.shape[1] * 4 for a in (pos, uv0, uv1, colors, tangents) if a is not None) + 12 + 4
        doc.budget.charge(len(idx) * per_vertex, pw, f"un-welding {len(idx)} vertices for flat normals")
        pos = pos[idx]
        uv0 = None if uv0 is None else uv0[idx]
        uv1 = None if uv1 is None else uv1[idx]
        colors = None if colors is None else colors[idx]
        tangents = None if tangents is None else tangents[idx]
        joints, joint_weights = (None, None) if joints is None else (joints[idx], joint_weights[idx])
        morph = None if morph is None else morph.take(idx)
        idx = np.arange(len(idx), dtype=np.uint32)
        normals = flat_normals(pos, idx)
    generated = 0
    mat = materials[material] if material >= 0 else None
    frame_uv = _tangent_frame_uv(mat)
    if tangents is None and kind == MODE_TRIANGLES and frame_uv is not None:
        uv = uv1 if frame_uv == 1 else uv0
        if uv is None:
            warnings.warn(f"{doc.path}: {pw} has a normal map or anisotropy but no texture coordinates; no tangents",
                          stacklevel=3)
        elif len(idx):
            doc.budget.charge(len(pos) * 16 + len(idx) * 32, pw, "generating tangents")
            tangents = generate_tangents(pos, normals, uv, idx)
            generated = 1
    prim_out = Primitive(
        positions=np.ascontiguousarray(pos, dtype=np.float32),
        indices=np.ascontiguousarray(idx, dtype=np.uint32),
        normals=None if normals is None else np.ascontiguousarray(normals, dtype=np.float32),
        tangents=None if tangents is None else np.ascontiguousarray(tangents, dtype=np.float32),
        texcoord0=None if uv0 is None else np.ascontiguousarray(uv0, dtype=np.float32),
        texcoord1=None if uv1 is None else np.ascontiguousarray(uv1, dtype=np.float32),
        colors=None if colors is None else np.ascontiguousarray(colors, dtype=np.float32),
        material=material,
        mode=kind,
        joints=joints, joint_weights=joint_weights, morph=morph, flat_normals=flat,
    )
    return prim_out, generated
