"""Batched float64 kernels of the pose update, written for few numpy calls per frame.

numpy's ``matmul`` on thousands of 4x4 matrices runs a small loop per matrix, and general helpers
(``np.cross``, ``np.linalg.norm``) add per-call overhead that dominates at these sizes. These kernels
give the same results as :func:`benzin.scene.mathutil.compose_trs` / ``normal_matrices`` and
``np.matmul`` (tests compare them) with the work arranged for numpy: elementwise formulas on whole
arrays, and the joint palette as one BLAS-backed batched product per joint.
"""

from __future__ import annotations

import numpy as np


def compose_into(out: np.ndarray, t: np.ndarray, q: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``out[...] = T·R·S`` for (..., 3) t, (..., 4) xyzw q (normalised here; 0 -> identity), (..., 3) s."""
    n2 = np.einsum("...i,...i->...", q, q)
    ok = n2 > 0
    inv = np.where(ok, 1.0 / np.sqrt(np.where(ok, n2, 1.0)), 0.0)
    x, y, z = q[..., 0] * inv, q[..., 1] * inv, q[..., 2] * inv
    w = np.where(ok, q[..., 3] * inv, 1.0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz, wx, wy, wz = x * y, x * z, y * z, w * x, w * y, w * z
    sx, sy, sz = s[..., 0], s[..., 1], s[..., 2]
    out[..., 0, 0] = (1 - 2 * (yy + zz)) * sx
    out[..., 0, 1] = 2 * (xy - wz) * sy
    out[..., 0, 2] = 2 * (xz + wy) * sz
    out[..., 1, 0] = 2 * (xy + wz) * sx
    out[..., 1, 1] = (1 - 2 * (xx + zz)) * sy
    out[..., 1, 2] = 2 * (yz - wx) * sz
    out[..., 2, 0] = 2 * (xz - wy) * sx
    out[..., 2, 1] = 2 * (yz + wx) * sy
    out[..., 2, 2] = (1 - 2 * (xx + yy)) * sz
    out[..., :3, 3] = t
    out[..., 3, :3] = 0.0
    out[..., 3, 3] = 1.0
    return out


def level_plan(parent: np.ndarray, levels: list) -> list:
    """Per depth level below the roots: (child, parent) as ints for a single node (views, no gathers),
    else as index arrays."""
    plan = []
    for level in levels:
        if len(level) == 1:
            plan.append((int(level[0]), int(parent[level[0]])))
        else:
            plan.append((level, parent[level]))
    return plan


def chain_in_place(world: np.ndarray, plan: list, parent: np.ndarray | None = None) -> None:
    """(I, Nn, 4, 4) holding local matrices -> world matrices, parents first (``level_plan``).

    One batched product per depth level costs a numpy call per level, which dominates for deep,
    narrow hierarchies (a 1,000-joint chain is 1,000 calls). There, with ``parent`` given, pointer
    jumping is used instead: ``world[i] = world[anc[i]] @ world[i]; anc[i] = anc[anc[i]]`` for all i at
    once, ceil(log2(depth)) rounds of one product each over every node still below an ancestor.
    The choice is a cost estimate: ~15 us per numpy call, ~0.2 us per 4x4 product on a 2017 server core.
    """
    depth = len(plan)
    count, n = world.shape[0], world.shape[1]
    rounds = int(np.ceil(np.log2(depth + 1))) if depth else 0
    if parent is not None and rounds * (15.0 + 0.3 * count * n) < depth * 15.0 + 0.2 * count * n:
        anc = parent.copy()
        while True:
            below = np.flatnonzero(anc >= 0)
            if below.size == 0:
                return
            world[:, below] = np.matmul(world[:, anc[below]], world[:, below])
            anc[below] = anc[anc[below]]
    for child, par in plan:
        if isinstance(child, int):
            world[:, child] = world[:, par] @ world[:, child]
        else:
            world[:, child] = np.matmul(world[:, par], world[:, child])


def joint_palette(world: np.ndarray, joint_nodes: np.ndarray, inverse_bind: np.ndarray) -> np.ndarray:
    """(I, J, 4, 4) ``world[:, joint_nodes[j]] @ inverse_bind[j]``.

    Arranged as J products of (I*4, 4) @ (4, 4), each of which numpy hands to BLAS, instead of I*J
    separate 4x4 products.
    """
    count, j = world.shape[0], len(joint_nodes)
    rows = world[:, joint_nodes].transpose(1, 0, 2, 3).reshape(j, count * 4, 4)
    return np.matmul(rows, inverse_bind).reshape(j, count, 4, 4).transpose(1, 0, 2, 3)


def inverse_transpose3(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) or (..., 4, 4) -> (..., 3, 3) inverse-transpose of the upper 3x3: cofactors / det,
    the cofactor matrix itself where det == 0 (as ``mathutil.normal_matrices``)."""
    a = m[..., :3, :3]
    c = np.empty(a.shape[:-2] + (3, 3))
    c[..., 0, 0] = a[..., 1, 1] * a[..., 2, 2] - a[..., 1, 2] * a[..., 2, 1]
    c[..., 0, 1] = a[..., 1, 2] * a[..., 2, 0] - a[..., 1, 0] * a[..., 2, 2]
    c[..., 0, 2] = a[..., 1, 0] * a[..., 2, 1] - a[..., 1, 1] * a[..., 2, 0]
    c[..., 1, 0] = a[..., 0, 2] * a[..., 2, 1] - a[..., 0, 1] * a[..., 2, 2]
    c[..., 1, 1] = a[..., 0, 0] * a[..., 2, 2] - a[..., 0, 2] * a[..., 2, 0]
    c[..., 1, 2] = a[..., 0, 1] * a[..., 2, 0] - a[..., 0, 0] * a[..., 2, 1]
    c[..., 2, 0] = a[..., 0, 1] * a[..., 1, 2] - a[..., 0, 2] * a[..., 1, 1]
    c[..., 2, 1] = a[..., 0, 2] * a[..., 1, 0] - a[..., 0, 0] * a[..., 1, 2]
    c[..., 2, 2] = a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]
    det = np.einsum("...i,...i->...", a[..., 0, :], c[..., 0, :])
    safe = np.where(np.abs(det) > 1e-300, det, 1.0)
    return c / safe[..., None, None]
