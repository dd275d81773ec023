"""glTF mesh primitives -> model.Primitive (indexed triangle lists, float32 attributes).

- modes (spec 3.7.2.1): TRIANGLES (4) as is; TRIANGLE_STRIP (5) triangle i is
  (v_i, v_{i+1+i%2}, v_{i+2-i%2}); TRIANGLE_FAN (6) triangle i is (v_{i+1}, v_{i+2}, v_0).
  POINTS/LINES/LINE_LOOP/LINE_STRIP are skipped with a warning: a triangle renderer would mis-draw them.
- non-indexed primitives get indices 0..N-1;
- missing NORMAL -> flat normals (the spec requires it), which means un-welding the vertices;
- missing TANGENT with a normal map -> generated (see benzin.scene.tangents).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..model import Mesh, Primitive
from ..tangents import generate_tangents
from .accessors import normalize_ints, read_accessor, read_float, read_indices
from .document import Document

FLOAT = (5126,)
QUANT_SIGNED = (5120, 5122)
QUANT_ANY = (5120, 5121, 5122, 5123)
MODE_NAMES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 4: "TRIANGLES", 5: "TRIANGLE_STRIP", 6: "TRIANGLE_FAN"}


def strip_to_list(idx: np.ndarray) -> np.ndarray:
    n = len(idx) - 2
    if n <= 0:
        return np.zeros(0, dtype=np.uint32)
    i = np.arange(n)
    odd = i % 2
    return np.stack([idx[i], idx[i + 1 + odd], idx[i + 2 - odd]], axis=1).reshape(-1).astype(np.uint32)


def fan_to_list(idx: np.ndarray) -> np.ndarray:
    n = len(idx) - 2
    if n <= 0:
        return np.zeros(0, dtype=np.uint32)
    i = np.arange(n)
    return np.stack([idx[i + 1], idx[i + 2], np.full(n, idx[0])], axis=1).reshape(-1).astype(np.uint32)


def flat_normals(pos: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Per-triangle normals for an already un-welded list (3 vertices per triangle)."""
    t = tri.reshape(-1, 3)
    n = np.cross(pos[t[:, 1]] - pos[t[:, 0]], pos[t[:, 2]] - pos[t[:, 0]]).astype(np.float64)
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(ln > 0, n / np.where(ln > 0, ln, 1), np.array([[0.0, 1.0, 0.0]]))
    return np.repeat(n, 3, axis=0).astype(np.float32)


def parse_mesh(doc: Document, index: int, materials: list, quantized: bool) -> tuple:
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
            out.append(p)
            generated += gen
    return Mesh(name=doc.get(m, "name", where, "str", f"mesh{index}"), primitives=out), generated


def _attr(doc, attrs, name, pw, types, ctypes):
    acc = attrs.get(name)
    if acc is None:
        return None
    doc.item("accessors", acc, f"{pw}/attributes/{name}")
    return read_float(doc, acc, f"{pw}/attributes/{name}", types, ctypes)


def _parse_primitive(doc, prim, pw, materials, quantized):
    mode = doc.get(prim, "mode", pw, "int", 4)
    if mode not in MODE_NAMES:
        doc.fail(pw + "/mode", f"unknown primitive mode {mode}")
    if mode < 4:
        warnings.warn(f"{doc.path}: {pw} uses mode {MODE_NAMES[mode]}, which benzin does not draw; skipped", stacklevel=3)
        return None, 0
    attrs = doc.get(prim, "attributes", pw, "dict")
    if "POSITION" not in attrs:
        warnings.warn(f"{doc.path}: {pw} has no POSITION attribute; skipped", stacklevel=3)
        return None, 0
    # KHR_mesh_quantization widens the allowed component types; the node transform carries the
    # de-quantization scale/offset, so plain ints are simply cast to float here.
    pos_ct = FLOAT + (QUANT_ANY if quantized else ())
    nrm_ct = FLOAT + (QUANT_SIGNED if quantized else ())
    uv_ct = FLOAT + (5121, 5123) + (QUANT_ANY if quantized else ())
    pos = _attr(doc, attrs, "POSITION", pw, ("VEC3",), pos_ct)
    acc_pos = attrs["POSITION"]
    if not np.all(np.isfinite(pos)):
        bad = int(np.argwhere(~np.isfinite(pos))[0][0])
        doc.fail(f"/accessors/{acc_pos}", f"POSITION contains NaN/Inf (first at vertex {bad})")
    n = len(pos)
    normals = _attr(doc, attrs, "NORMAL", pw, ("VEC3",), nrm_ct)
    tangents = _attr(doc, attrs, "TANGENT", pw, ("VEC4",), nrm_ct)
    uv0 = _attr(doc, attrs, "TEXCOORD_0", pw, ("VEC2",), uv_ct)
    uv1 = _attr(doc, attrs, "TEXCOORD_1", pw, ("VEC2",), uv_ct)
    colors = _attr(doc, attrs, "COLOR_0", pw, ("VEC3", "VEC4"), FLOAT + (5121, 5123))
    if colors is not None:
        ca = doc.array("accessors")[attrs["COLOR_0"]]
        if ca["componentType"] != 5126 and not ca.get("normalized", False):
            # COLOR_0 integers must be normalized per spec; treat them so rather than as 0..255 floats
            colors = normalize_ints(read_accessor(doc, attrs["COLOR_0"], pw)[0], ca["componentType"])
        if colors.shape[1] == 3:
            colors = np.c_[colors, np.ones((len(colors), 1), np.float32)]
    for name, arr in (("NORMAL", normals), ("TANGENT", tangents), ("TEXCOORD_0", uv0), ("TEXCOORD_1", uv1), ("COLOR_0", colors)):
        if arr is not None and len(arr) != n:
            doc.fail(f"{pw}/attributes/{name}", f"{name} has {len(arr)} elements but POSITION has {n}")
    ind_acc = doc.get(prim, "indices", pw, "int", None)
    if ind_acc is not None:
        doc.item("accessors", ind_acc, pw + "/indices")
        idx = read_indices(doc, ind_acc, pw + "/indices")
        if idx.size and int(idx.max()) >= n:
            doc.fail(f"/accessors/{ind_acc}", f"index {int(idx.max())} is past the vertex count {n} (referenced by {pw}/indices)")
    else:
        idx = np.arange(n, dtype=np.uint32)
    if mode == 5:
        idx = strip_to_list(idx)
    elif mode == 6:
        idx = fan_to_list(idx)
    elif len(idx) % 3:
        warnings.warn(f"{doc.path}: {pw} has {len(idx)} indices, not a multiple of 3; trailing ones dropped", stacklevel=3)
        idx = idx[: len(idx) - len(idx) % 3]
    material = doc.ref(prim, "material", pw, "materials")
    material = -1 if material is None else material
    if normals is None:
        # flat shading needs one vertex per triangle corner: un-weld every attribute
        pos = pos[idx]
        uv0 = None if uv0 is None else uv0[idx]
        uv1 = None if uv1 is None else uv1[idx]
        colors = None if colors is None else colors[idx]
        tangents = None if tangents is None else tangents[idx]
        idx = np.arange(len(idx), dtype=np.uint32)
        normals = flat_normals(pos, idx)
    generated = 0
    mat = materials[material] if material >= 0 else None
    if tangents is None and mat is not None and mat.normal_texture is not None:
        uv = uv1 if mat.normal_texture.texcoord == 1 else uv0
        if uv is None:
            warnings.warn(f"{doc.path}: {pw} has a normal map but no texture coordinates; no tangents", stacklevel=3)
        elif len(idx):
            tangents = generate_tangents(pos, normals, uv, idx)
            generated = 1
    prim_out = Primitive(
        positions=np.ascontiguousarray(pos, dtype=np.float32),
        indices=np.ascontiguousarray(idx, dtype=np.uint32),
        normals=np.ascontiguousarray(normals, dtype=np.float32),
        tangents=None if tangents is None else np.ascontiguousarray(tangents, dtype=np.float32),
        texcoord0=None if uv0 is None else np.ascontiguousarray(uv0, dtype=np.float32),
        texcoord1=None if uv1 is None else np.ascontiguousarray(uv1, dtype=np.float32),
        colors=None if colors is None else np.ascontiguousarray(colors, dtype=np.float32),
        material=material,
    )
    return prim_out, generated
