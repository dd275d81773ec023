"""Tangent generation for normal mapping, in the MikkTSpace spirit (not the reference library).

Per triangle, from the UV derivatives (Lengyel's method)::

    e1 = p1 - p0, e2 = p2 - p0, (du1, dv1) = uv1 - uv0, (du2, dv2) = uv2 - uv0
    r = 1 / (du1*dv2 - du2*dv1)
    T = (e1*dv2 - e2*dv1) * r          (dP/du)
    B = (e2*du1 - e1*du2) * r          (dP/dv)

Each triangle's T and B are accumulated at its three corners weighted by the corner angle
(MikkTSpace also weights by angle, which makes the result independent of how a surface is
triangulated). Per vertex the tangent is Gram-Schmidt orthogonalised against the normal,
``t = normalize(T - n (n·T))``, and the handedness is ``w = sign(dot(cross(n, t), B'))``.

glTF puts the UV origin at the top-left, so "up" in a normal map is -v. B' is therefore -dP/dv,
which gives w = +1 for an unmirrored layout and w = -1 where U is mirrored, matching what
exporters (Blender's MikkTSpace on flipped V) write; shaders use ``bitangent = cross(n, t) * w``.

Vertices are not split: a vertex shared by triangles with opposite UV handedness keeps the
handedness of the summed bitangent. Degenerate UVs (r infinite) contribute nothing; a vertex left
without a usable tangent gets an arbitrary unit vector perpendicular to its normal.
"""

from __future__ import annotations

import numpy as np


def _corner_angles(p0, p1, p2):
    def ang(a, b, c):  # angle at a
        u = b - a
        v = c - a
        nu = np.linalg.norm(u, axis=1)
        nv = np.linalg.norm(v, axis=1)
        cos = np.einsum("ij,ij->i", u, v) / np.maximum(nu * nv, 1e-30)
        return np.arccos(np.clip(cos, -1.0, 1.0))

    return ang(p0, p1, p2), ang(p1, p2, p0), ang(p2, p0, p1)


def any_perpendicular(n: np.ndarray) -> np.ndarray:
    """Unit vectors perpendicular to each row of ``n``."""
    a = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    t = np.cross(n, a)
    return t / np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-30)


def generate_tangents(positions, normals, uvs, indices) -> np.ndarray:
    """(N, 4) float32 tangents (xyz unit, w = ±1) for an indexed triangle list."""
    p = np.asarray(positions, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    uv = np.asarray(uvs, dtype=np.float64)
    tri = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    i0, i1, i2 = tri[:, 0], tri[:, 1], tri[:, 2]
    p0, p1, p2 = p[i0], p[i1], p[i2]
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = uv[i1] - uv[i0], uv[i2] - uv[i0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-20
    r = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    t = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
    b = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
    acc_t = np.zeros_like(p)
    acc_b = np.zeros_like(p)
    for idx, w in zip((i0, i1, i2), _corner_angles(p0, p1, p2)):
        np.add.at(acc_t, idx, t * w[:, None])
        np.add.at(acc_b, idx, b * w[:, None])
    nn = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
    tt = acc_t - nn * np.einsum("ij,ij->i", nn, acc_t)[:, None]
    length = np.linalg.norm(tt, axis=1, keepdims=True)
    good = length[:, 0] > 1e-12
    tt = np.where(good[:, None], tt / np.maximum(length, 1e-30), any_perpendicular(nn))
    hand = np.einsum("ij,ij->i", np.cross(nn, tt), -acc_b)
    w = np.where(hand < 0, -1.0, 1.0)
    return np.c_[tt, w].astype(np.float32)
