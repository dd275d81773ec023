"""Conservative bounds of a posed model (model space, float64): for culling and camera framing.

- morph targets widen a primitive's rest box by, per axis, sum_t min(w_t dmin_t, w_t dmax_t) below
  and sum_t max(...) above (dmin_t/dmax_t: the target's smallest/largest delta), which contains
  every morphed vertex;
- a skinned primitive (spec 3.7.3.2: the node transform is ignored) is bounded joint by joint: the
  box of the (morph-widened) bind-space vertices a joint influences, through that joint's matrix.
  A skinned vertex is a convex combination of its joints' images of it, each inside its joint's
  transformed box, so the union of those boxes holds it;
- anything else: the box's corners through the node's posed matrix.
The result is padded by 1e-6 of its largest coordinate: float32 joint weights sum to 1 only within
~1e-7, so a skinned vertex may sit that far outside the exact convex hull.
"""

from __future__ import annotations

import numpy as np

from .pose import instance_offsets

_CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], np.float64)


def _corners(lo, hi):
    """(..., 8, 3) corners of boxes (..., 3)."""
    return lo[..., None, :] + _CORNERS * (hi - lo)[..., None, :]


def _through(m, lo, hi):
    """Box of the corners of (..., 3) boxes transformed by (..., 4, 4) affine matrices."""
    c = np.einsum("...rc,...kc->...kr", m[..., :3, :3], _corners(lo, hi)) + m[..., None, :3, 3]
    return c.min(axis=-2), c.max(axis=-2)


def morph_margin(prim, weights):
    """(below (3,), above (3,)) added to the rest box by the current morph weights."""
    if prim.morph is None or weights is None or not len(weights):
        return np.zeros(3), np.zeros(3)
    d = prim.morph.positions
    dmin, dmax = d.min(axis=1).astype(np.float64), d.max(axis=1).astype(np.float64)  # (T, 3)
    w = np.asarray(weights, np.float64)[:, None]
    return np.minimum(w * dmin, w * dmax).sum(axis=0), np.maximum(w * dmin, w * dmax).sum(axis=0)


def joint_boxes(prim, joint_count: int):
    """(J, 3) lo and hi of the bind-space vertices each joint influences (inf where none)."""
    lo = np.full((joint_count, 3), np.inf)
    hi = np.full((joint_count, 3), -np.inf)
    used = prim.joint_weights > 0
    j = prim.joints[used].astype(np.int64)
    p = np.broadcast_to(prim.positions[:, None, :], prim.joints.shape + (3,))[used].astype(np.float64)
    np.minimum.at(lo, j, p)
    np.maximum.at(hi, j, p)
    return lo, hi


def posed_bounds(pose):
    """(lo, hi) model-space float64 box around every primitive of the posed model; zeros when empty."""
    model, rig = pose.model, pose.rig
    cache = rig.joint_box_cache
    los, his = [], []
    for mi in model.instances:
        node = model.nodes[mi.node]
        weights = pose.morph_weights(mi.node)
        skinned = node.skin in rig.skin_offsets
        for prim in model.meshes[mi.mesh].primitives:
            below, above = morph_margin(prim, weights)
            if skinned and prim.joints is not None:
                pal = pose.skin_palette(node.skin)
                key = (id(prim), node.skin)
                if key not in cache:
                    cache[key] = joint_boxes(prim, len(pal))
                lo, hi = cache[key]
                ok = np.isfinite(lo[:, 0])
                blo, bhi = _through(pal[ok], lo[ok] + below, hi[ok] + above)
                anchor = pose.anchors[rig.skin_slot[node.skin]]
                los.append(blo.min(axis=0) + anchor)
                his.append(bhi.max(axis=0) + anchor)
            else:
                plo, phi = prim.bounds()
                # every placement (EXT_mesh_gpu_instancing: one array): the box about its centre c with
                # half extent e lands at M c with half extent |M3| e, as Model.bounds moves it
                m = np.matmul(pose.node_world[mi.node], instance_offsets(model, mi))
                c, e = (plo + below + phi + above) / 2, (phi + above - plo - below) / 2
                centre = m[:, :3, :3] @ c + m[:, :3, 3]
                half = np.abs(m[:, :3, :3]) @ e
                los.append((centre - half).min(axis=0))
                his.append((centre + half).max(axis=0))
    if not los:
        return np.zeros(3), np.zeros(3)
    lo, hi = np.min(los, axis=0), np.max(his, axis=0)
    pad = 1e-6 * max(float(np.abs(lo).max()), float(np.abs(hi).max()))
    return lo - pad, hi + pad


def _margins(prim, weights):
    """(below, above) (R, 3) morph margins for weights (R, T), vectorised over rows."""
    d = prim.morph.positions
    dmin, dmax = d.min(axis=1).astype(np.float64), d.max(axis=1).astype(np.float64)  # (T, 3)
    wp, wn = np.clip(weights, 0, None), np.clip(weights, None, 0)
    return wp @ dmin + wn @ dmax, wp @ dmax + wn @ dmin


def copy_bounds(arrays, rows, node: int, prim, skin: int = -1, targets: int = 0):
    """(lo, hi), each (R, 3): boxes of the deformed copies of ``prim`` for ``rows`` of a PoseArrays block,
    in the space the copies are in (a skinned copy: its skin's anchor space; else the mesh's), by the
    rules of the module doc and padded like ``posed_bounds``. Vectorised over rows (no loop per pose)."""
    rig, rows = arrays.rig, np.asarray(rows, np.int64)
    below = above = np.zeros((len(rows), 3))
    if targets:
        below, above = _margins(prim, arrays.weights[rows, node, :targets])
    if skin >= 0:
        first, count = rig.skin_offsets[skin]
        key = (id(prim), skin)
        if key not in rig.joint_box_cache:
            rig.joint_box_cache[key] = joint_boxes(prim, count)
        jlo, jhi = rig.joint_box_cache[key]
        ok = np.flatnonzero(np.isfinite(jlo[:, 0]))
        pal = arrays.palette[rows][:, first + ok]  # (R, J', 4, 4)
        lo, hi = _through(pal, jlo[ok][None] + below[:, None], jhi[ok][None] + above[:, None])
        lo, hi = lo.min(axis=1), hi.max(axis=1)
    else:
        plo, phi = prim.bounds()
        lo, hi = plo + below, phi + above
    pad = 1e-6 * np.maximum(np.abs(lo).max(axis=1), np.abs(hi).max(axis=1))[:, None]
    return lo - pad, hi + pad
