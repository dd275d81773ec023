"""Index-list conversions and generated normals shared by the importers (glTF, trimesh, arrays).

glTF 2.0 section 3.7.2.1: TRIANGLE_STRIP triangle i is (v_i, v_{i+1+i%2}, v_{i+2-i%2});
TRIANGLE_FAN triangle i is (v_{i+1}, v_{i+2}, v_0); a LINE_STRIP of n vertices draws the n-1
segments (v_i, v_{i+1}); a LINE_LOOP adds the closing segment (v_{n-1}, v_0). Normals are
generated in float64 and returned as float32.
"""

from __future__ import annotations

import numpy as np

FALLBACK_NORMAL = (0.0, 1.0, 0.0)  # for vertices (or triangles) without any area


def strip_to_list(idx: np.ndarray) -> np.ndarray:
    """Triangle strip -> triangle list, uint32."""
    n = len(idx) - 2
    if n <= 0:
        return np.zeros(0, dtype=np.uint32)
    i = np.arange(n)
    odd = i % 2
    return np.stack([idx[i], idx[i + 1 + odd], idx[i + 2 - odd]], axis=1).reshape(-1).astype(np.uint32)


def fan_to_list(idx: np.ndarray) -> np.ndarray:
    """Triangle fan -> triangle list, uint32."""
    n = len(idx) - 2
    if n <= 0:
        return np.zeros(0, dtype=np.uint32)
    i = np.arange(n)
    return np.stack([idx[i + 1], idx[i + 2], np.full(n, idx[0])], axis=1).reshape(-1).astype(np.uint32)


def strip_to_lines(idx) -> np.ndarray:
    """Line strip (n indices) -> line list of the n-1 segments, (2(n-1),) uint32."""
    idx = np.asarray(idx, dtype=np.uint32).reshape(-1)
    if len(idx) < 2:
        return np.zeros(0, dtype=np.uint32)
    return np.stack([idx[:-1], idx[1:]], axis=1).reshape(-1)


def loop_to_lines(idx) -> np.ndarray:
    """Line loop (n indices) -> line list of the n segments including the closing one, (2n,) uint32."""
    idx = np.asarray(idx, dtype=np.uint32).reshape(-1)
    if len(idx) < 2:
        return np.zeros(0, dtype=np.uint32)
    return np.stack([idx, np.roll(idx, -1)], axis=1).reshape(-1)


def _unit_rows(n: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(n, axis=1, keepdims=True)
    ok = length > 0
    return np.where(ok, n / np.where(ok, length, 1.0), np.array([FALLBACK_NORMAL]))


def flat_normals(pos: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Per-triangle normals for an already un-welded list (3 vertices per triangle), (N, 3) float32."""
    p = np.asarray(pos, dtype=np.float64)
    t = np.asarray(tri, dtype=np.int64).reshape(-1, 3)
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    return np.repeat(_unit_rows(n), 3, axis=0).astype(np.float32)


def smooth_normals(positions, indices) -> np.ndarray:
    """Area-weighted vertex normals of an indexed triangle list, (N, 3) float32.

    Each triangle adds its unnormalised cross product (twice its area times its unit normal) to its
    three corners; the sums are normalised. Vertices with no area around them get FALLBACK_NORMAL.
    Accumulated with ``np.bincount`` (one pass per corner and axis), which is far faster than
    ``np.add.at`` on large meshes.
    """
    p = np.asarray(positions, dtype=np.float64)
    t = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    face = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    acc = np.zeros((len(p), 3))
    for corner in range(3):
        for axis in range(3):
            acc[:, axis] += np.bincount(t[:, corner], weights=face[:, axis], minlength=len(p))
    return _unit_rows(acc).astype(np.float32)
