"""The float64 reference for morphing and skinning: what a GPU deformation pass must reproduce.

Order (glTF 2.0 spec 3.7.2.2 and 3.7.3): morph targets first, then skinning, per vertex:

1. morph:   p = p0 + sum_t w_t dP_t,   n = n0 + sum_t w_t dN_t,   t = t0.xyz + sum_t w_t dT_t
2. skin:    M = sum_i w_i palette[j_i]             (4x4; the weights of a vertex sum to 1)
            N = sum_i w_i normal_palette[j_i]      (3x3 inverse-transposes, as the Sample Viewer blends)
            p' = M p (affine),  n' = N n,  t' = M3 t  (M3 = upper 3x3 of M)
3. normalise n' and t'; the tangent's handedness w is copied unchanged. Zero-length results stay 0.
4. a primitive with ``flat_normals`` (the file had no NORMAL, vertices are un-welded per triangle)
   gets its normals recomputed from the deformed triangle instead (spec: flat normals of the mesh
   as drawn).

Positions come out in the palette's space: with ``Pose.skin_palette`` that is the skin's anchor
space (add ``Pose.anchors`` for model space, see :mod:`benzin.scene.pose`); without skinning the
mesh's own space. ``deform_instance`` does the bookkeeping for one mesh instance of a posed model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .pose import instance_offsets


@dataclass
class Deformed:
    positions: np.ndarray  # (N, 3) float64
    normals: np.ndarray | None  # (N, 3) float64, unit (or 0)
    tangents: np.ndarray | None  # (N, 4) float64, xyz unit (or 0), w = handedness


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 0, v / np.where(n > 0, n, 1.0), 0.0)


def flat_triangle_normals(p: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Per-vertex normals of an un-welded triangle list: each corner gets its triangle's normal."""
    tri = indices.reshape(-1, 3).astype(np.int64)
    n = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    out = np.zeros_like(p)
    out[tri.ravel()] = np.repeat(n, 3, axis=0)
    return out


def morph(prim, weights) -> tuple:
    """(positions, normals or None, tangent xyz or None) of ``prim`` after its morph targets, float64."""
    p = prim.positions.astype(np.float64)
    n = None if prim.normals is None else prim.normals.astype(np.float64)
    t = None if prim.tangents is None else prim.tangents[:, :3].astype(np.float64)
    mt = prim.morph
    if mt is None or weights is None or not np.any(weights):
        return p, n, t
    w = np.asarray(weights, np.float64)
    if len(w) != mt.count:
        raise ValueError(f"{len(w)} morph weights for {mt.count} targets")
    p = p + np.einsum("t,tnc->nc", w, mt.positions.astype(np.float64))
    if n is not None and mt.normals is not None:
        n = n + np.einsum("t,tnc->nc", w, mt.normals.astype(np.float64))
    if t is not None and mt.tangents is not None:
        t = t + np.einsum("t,tnc->nc", w, mt.tangents.astype(np.float64))
    return p, n, t


def blend(joints: np.ndarray, weights: np.ndarray, palette: np.ndarray) -> np.ndarray:
    """(N, r, c) per-vertex sum_i w_i palette[j_i] (palette (J, r, c))."""
    return np.einsum("nk,nkrc->nrc", weights.astype(np.float64), palette[joints.astype(np.int64)])


def deform(prim, morph_weights=None, palette=None, normal_palette=None) -> Deformed:
    """Morph, then skin with ``palette`` (J, 4, 4) / ``normal_palette`` (J, 3, 3) when given."""
    p, n, t = morph(prim, morph_weights)
    if palette is not None and prim.joints is not None:
        m = blend(prim.joints, prim.joint_weights, palette)
        p = np.einsum("nrc,nc->nr", m[:, :3, :3], p) + m[:, :3, 3]
        if n is not None:
            nm = blend(prim.joints, prim.joint_weights, normal_palette)
            n = np.einsum("nrc,nc->nr", nm, n)
        if t is not None:
            t = np.einsum("nrc,nc->nr", m[:, :3, :3], t)
    if prim.flat_normals and n is not None:
        n = flat_triangle_normals(p, prim.indices)
    tangents = None if t is None else np.concatenate([_unit(t), prim.tangents[:, 3:4].astype(np.float64)], axis=1)
    return Deformed(positions=p, normals=None if n is None else _unit(n), tangents=tangents)


def deform_instance(pose, mesh_instance, placement: int = 0) -> list:
    """[Deformed] per primitive of one ``Model.instances`` entry of a posed model, in model space (its
    ``placement``-th EXT_mesh_gpu_instancing instance when it has several).

    Skinned (the node has a usable skin and the primitive JOINTS_0): anchor + palette-space result,
    the node's own transform ignored (spec 3.7.3.2). Otherwise the morphed mesh placed by the node's
    posed world matrix (normals by its inverse-transpose).
    """
    model = pose.model
    node = model.nodes[mesh_instance.node]
    weights = pose.morph_weights(mesh_instance.node)
    skinned = node.skin in pose.rig.skin_offsets
    out = []
    for prim in model.meshes[mesh_instance.mesh].primitives:
        if skinned and prim.joints is not None:
            d = deform(prim, weights, pose.skin_palette(node.skin), pose.skin_normal_palette(node.skin))
            d.positions = d.positions + pose.anchors[pose.rig.skin_slot[node.skin]]
        else:
            d = deform(prim, weights)
            w = pose.node_world[mesh_instance.node] @ instance_offsets(model, mesh_instance)[placement]
            d.positions = d.positions @ w[:3, :3].T + w[:3, 3]
            inv_t = np.linalg.inv(w[:3, :3]).T if abs(np.linalg.det(w[:3, :3])) > 1e-300 else w[:3, :3]
            if d.normals is not None:
                d.normals = _unit(d.normals @ inv_t.T)
            if d.tangents is not None:
                d.tangents[:, :3] = _unit(d.tangents[:, :3] @ w[:3, :3].T)
        out.append(d)
    return out
