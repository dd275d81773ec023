"""A primitive's deformation attributes: JOINTS_n / WEIGHTS_n (spec 3.7.3.3) and morph targets (3.7.2.2).

Influences come out as ``(N, K)`` arrays with K = 4 (one set) or 8 (two or more sets):
- JOINTS_n: VEC4 unsigned byte/short -> uint16; WEIGHTS_n: VEC4 float or normalized unsigned
  byte/short -> float32;
- more than 8 influences (JOINTS_2...): each vertex keeps its 8 largest weights (a warning says how
  many vertices lost a non-zero weight);
- rows are normalised to sum to 1 (the spec requires it; quantized weights rarely do exactly);
- **a row summing to 0** gets weight 1 on its first slot, so the vertex follows the joint JOINTS_0[0]
  instead of collapsing to the origin (the skin matrix would be all zeros); counted in a warning;
- slots with weight 0 get joint 0, so a GPU pass never reads past the joint palette.
NaN/Inf or negative weights are an AssetError at the accessor.

Morph targets: POSITION / NORMAL / TANGENT deltas (VEC3; float, or the normalized/plain byte and
short types of KHR_mesh_quantization); a target lacking one of them contributes zero to it. Other
target attributes (TEXCOORD_n, COLOR_n) are ignored with a warning.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..animation_data import MAX_INFLUENCES, MorphTargets
from .accessors import read_accessor, read_float
from .document import Document

TARGET_ATTRIBUTES = ("POSITION", "NORMAL", "TANGENT")


def read_influences(doc: Document, attrs: dict, pw: str, n: int):
    """-> (joints (N, K) uint16, weights (N, K) float32), or (None, None) without JOINTS_0."""
    j_sets, w_sets = [], []
    k = 0
    while f"JOINTS_{k}" in attrs or f"WEIGHTS_{k}" in attrs:
        jn, wn = f"JOINTS_{k}", f"WEIGHTS_{k}"
        for have, other in ((jn, wn), (wn, jn)):
            if have in attrs and other not in attrs:
                doc.fail(f"{pw}/attributes/{have}", f"{have} without {other}")
        ja, wa = attrs[jn], attrs[wn]
        doc.item("accessors", ja, f"{pw}/attributes/{jn}")
        doc.item("accessors", wa, f"{pw}/attributes/{wn}")
        joints, jacc = read_accessor(doc, ja, f"{pw}/attributes/{jn}")
        if jacc["type"] != "VEC4" or jacc["componentType"] not in (5121, 5123):
            doc.fail(f"/accessors/{ja}",
                     f"{jn} must be VEC4 unsigned byte/short, got {jacc['type']}/{jacc['componentType']}")
        wacc = doc.array("accessors")[wa]
        if wacc.get("componentType") != 5126 and not wacc.get("normalized", False):
            doc.fail(f"/accessors/{wa}", f"{wn} must be float or normalized unsigned byte/short")
        weights = read_float(doc, wa, f"{pw}/attributes/{wn}", ("VEC4",), (5126, 5121, 5123)).astype(np.float64)
        for name, arr, acc in ((jn, joints, ja), (wn, weights, wa)):
            if len(arr) != n:
                doc.fail(f"{pw}/attributes/{name}", f"{name} has {len(arr)} elements but POSITION has {n}")
        if not np.all(np.isfinite(weights)):
            first = int(np.argwhere(~np.isfinite(weights))[0][0])
            doc.fail(f"/accessors/{wa}", f"{wn} contains NaN/Inf (first at vertex {first})")
        if np.any(weights < 0):
            first = int(np.argwhere(weights < 0)[0][0])
            doc.fail(f"/accessors/{wa}", f"{wn} has negative weights (first at vertex {first})")
        j_sets.append(joints.astype(np.int64))
        w_sets.append(weights)
        k += 1
    if not j_sets:
        return None, None
    joints, weights = np.concatenate(j_sets, axis=1), np.concatenate(w_sets, axis=1)
    if joints.shape[1] > MAX_INFLUENCES:
        order = np.argsort(-weights, axis=1, kind="stable")
        lost = int(np.count_nonzero(np.take_along_axis(weights, order[:, MAX_INFLUENCES:], 1).max(axis=1) > 0))
        order = order[:, :MAX_INFLUENCES]
        joints, weights = np.take_along_axis(joints, order, 1), np.take_along_axis(weights, order, 1)
        if lost:
            warnings.warn(f"{doc.path}: {pw} has more than {MAX_INFLUENCES} joint influences; {lost} vertices "
                          f"keep their {MAX_INFLUENCES} largest weights", stacklevel=4)
    total = weights.sum(axis=1)
    zero = total <= 0
    if np.any(zero):
        warnings.warn(f"{doc.path}: {pw}: {int(zero.sum())} vertices have joint weights summing to 0; "
                      "they follow their first joint (JOINTS_0.x)", stacklevel=4)
        weights[zero, 0] = 1.0
        total[zero] = 1.0
    weights /= total[:, None]
    joints[weights == 0] = 0
    return joints.astype(np.uint16), weights.astype(np.float32)


def read_morph_targets(doc: Document, prim: dict, pw: str, n: int, quantized: bool) -> MorphTargets | None:
    targets = doc.get(prim, "targets", pw, "list", None)
    if not targets:
        return None
    ctypes = (5126,) + ((5120, 5121, 5122, 5123) if quantized else ())
    out = {name: [] for name in TARGET_ATTRIBUTES}
    ignored = set()
    for t, target in enumerate(targets):
        tw = f"{pw}/targets/{t}"
        if not isinstance(target, dict):
            doc.fail(tw, "expected an object")
        ignored |= set(target) - set(TARGET_ATTRIBUTES)
        for name in TARGET_ATTRIBUTES:
            acc = target.get(name)
            if acc is None:
                out[name].append(None)
                continue
            doc.item("accessors", acc, f"{tw}/{name}")
            d = read_float(doc, acc, f"{tw}/{name}", ("VEC3",), ctypes)
            if len(d) != n:
                doc.fail(f"{tw}/{name}", f"target {name} has {len(d)} elements but POSITION has {n}")
            if not np.all(np.isfinite(d)):
                doc.fail(f"/accessors/{acc}", f"morph target {name} contains NaN/Inf")
            out[name].append(d)
    if ignored:
        warnings.warn(f"{doc.path}: {pw} morph targets for {sorted(ignored)} are ignored", stacklevel=4)

    def stack(name):
        rows = out[name]
        if all(r is None for r in rows):
            return None
        return np.stack([np.zeros((n, 3), np.float32) if r is None else r.astype(np.float32) for r in rows])

    positions = stack("POSITION")
    if positions is None:
        positions = np.zeros((len(targets), n, 3), np.float32)
    return MorphTargets(positions=positions, normals=stack("NORMAL"), tangents=stack("TANGENT"))
