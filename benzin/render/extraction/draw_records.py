"""Per-draw records written in bulk: ``DrawRecords`` (world + normal matrices -> the draw buffer) and
``ArrayWorlds`` (the world matrices of every ``TransformArray`` row, appended to the transform system's).

``DrawRecords.write`` is the one per-frame cost of moving things: one gather of the draws' world
matrices, the inverse-transpose by cofactors (closed form, elementwise over all draws: numpy's
batched ``linalg.inv``/``det`` run LAPACK once per 3x3, ~10x slower at 100,000 draws), and one
buffer write of a record array kept from frame to frame (its static fields -- material, base vertex, size --
are written only when the draws change). A degenerate matrix (|det| <= 1e-300, a zero scale) gets
zero normal vectors, guarded in the WGSL.
"""

from __future__ import annotations

import numpy as np

from ...scene.mathutil import CHUNK, TRSWork
from ...scene.transform_array import world_matrices
from ..camera_relative import split_hi_lo
from ..gpu_structs import DRAW


class DrawRecords:
    def __init__(self):
        self.rec = DRAW.zeros(0)
        self._static = None  # (material, base_vertex, size) arrays the static fields were written from
        self._w = np.empty((0, 4, 4))
        self._m = np.empty((3, 3, CHUNK))  # one chunk of 3x3 matrices as contiguous rows (cache-resident)
        self._c = np.empty((3, 3, CHUNK))  # ... their cofactors, then the inverse
        self._t = np.empty((3, CHUNK))
        self._mirrored = np.zeros(0, bool)

    def write(self, buffer, worlds, rows, local, material, base_vertex, size) -> np.ndarray:
        """Fill and upload the records of draws ``rows`` (rows of ``worlds``, times ``local`` unless None;
        ``rows`` may be a slice); ``size``: points' and lines' size in pixels (0 for triangles); returns each
        draw's mirrored flag (negative determinant)."""
        n = (rows.stop - rows.start) if isinstance(rows, slice) else len(rows)
        if len(self.rec) != n:
            self.rec, self._w, self._mirrored = DRAW.zeros(n), np.empty((n, 4, 4)), np.zeros(n, bool)
            self._static = None
        rec = self.rec
        if self._static is None or any(a is not b for a, b in zip(self._static, (material, base_vertex, size))):
            rec["material"] = material
            rec["base_vertex"] = base_vertex
            rec["size"] = size
            self._static = (material, base_vertex, size)
        if isinstance(rows, slice):
            w = worlds[rows]
        else:
            w = np.take(worlds, rows, axis=0, out=self._w)
        if local is not None:
            w = np.matmul(w, local, out=self._w if w is not self._w else np.empty_like(w))
        normal, flags = rec["normal_from_model"], rec["flags"]
        rows = (rec["model_x"], rec["model_y"], rec["model_z"])
        for lo in range(0, n, CHUNK):
            hi = min(lo + CHUNK, n)
            # world_from_model as three rows (xyz: the 3x3, w: the translation's float32 part) and the
            # translation's remainder: camera-independent hi/lo (camera_relative.split_hi_lo)
            t_hi, t_lo = split_hi_lo(w[lo:hi, :3, 3])
            for axis, row in enumerate(rows):
                np.copyto(row[lo:hi, :3], w[lo:hi, axis, :3], casting="same_kind")
                row[lo:hi, 3] = t_hi[:, axis]
            rec["translation_lo"][lo:hi] = t_lo
            inv = self._inverse_rows(w[lo:hi], self._mirrored[lo:hi])
            # M^-1 row by row = the columns of M^-T (the normal matrix) in WGSL's column-major storage.
            np.copyto(normal[lo:hi, :, :3], inv.transpose(2, 0, 1), casting="same_kind")
        np.copyto(flags, self._mirrored, casting="unsafe")
        buffer.write(rec)
        return self._mirrored

    def _inverse_rows(self, w, mirrored):
        """M^-1 of a chunk's upper 3x3s as (3, 3, k) rows: cofactors / det, zero where |det| <= 1e-300."""
        k = len(w)
        m, c, t = self._m[:, :, :k], self._c[:, :, :k], self._t[:, :k]
        np.copyto(m, w[:, :3, :3].transpose(1, 2, 0))
        a, b, det = t

        def cof(i, j, p, q, r, u):  # c[i][j] = m[p] * m[q] - m[r] * m[u]
            np.multiply(m[p], m[q], out=a)
            np.multiply(m[r], m[u], out=b)
            np.subtract(a, b, out=c[i, j])

        cof(0, 0, (1, 1), (2, 2), (1, 2), (2, 1))
        cof(0, 1, (1, 2), (2, 0), (1, 0), (2, 2))
        cof(0, 2, (1, 0), (2, 1), (1, 1), (2, 0))
        cof(1, 0, (0, 2), (2, 1), (0, 1), (2, 2))
        cof(1, 1, (0, 0), (2, 2), (0, 2), (2, 0))
        cof(1, 2, (0, 1), (2, 0), (0, 0), (2, 1))
        cof(2, 0, (0, 1), (1, 2), (0, 2), (1, 1))
        cof(2, 1, (0, 2), (1, 0), (0, 0), (1, 2))
        cof(2, 2, (0, 0), (1, 1), (0, 1), (1, 0))
        np.multiply(m[0, 0], c[0, 0], out=det)
        for j in (1, 2):
            np.multiply(m[0, j], c[0, j], out=a)
            np.add(det, a, out=det)
        np.less(det, 0.0, out=mirrored)
        np.abs(det, out=a)
        np.greater(a, 1e-300, out=self._ok(k))
        b.fill(0.0)
        np.divide(1.0, det, out=b, where=self._ok(k))
        np.multiply(c, b, out=c)  # cofactor / det: C^T / det is M^-1, so M^-1[i][j] = c[j][i]
        return c.transpose(1, 0, 2)

    def _ok(self, k):
        if getattr(self, "_okbuf", None) is None or len(self._okbuf) < CHUNK:
            self._okbuf = np.empty(CHUNK, bool)
        return self._okbuf[:k]


class ArrayWorlds:
    """The TransformArray rows of one scene structure: draw rows ``base ..`` after the ``base`` rows of
    the transform system, each array's world matrices recomputed only when it (or its parent) moved."""

    def __init__(self, base: int):
        self.base = base
        self.items = []  # [array, parent row or None, first row, cached parent world, version written]
        self.total = 0
        self._ext = None

    def add(self, arr, parent_row, ts_worlds):
        """Rows for ``arr`` (placed by the transform-system row ``parent_row``, or None); returns
        (row indices, the rows' current world matrices)."""
        first = self.base + self.total
        parent = None if parent_row is None else ts_worlds[parent_row]
        self.items.append([arr, parent_row, first, None, None])
        self.total += len(arr)
        return np.arange(first, first + len(arr), dtype=np.int64), world_matrices(arr, parent)

    def versions(self) -> tuple:
        return tuple(item[0].version for item in self.items)

    def extend(self, ts_worlds):
        """The transform system's worlds followed by every array row's (ts_worlds itself without arrays)."""
        if not self.items:
            return ts_worlds
        if self._ext is None or len(self._ext) != self.base + self.total:
            self._ext = np.empty((self.base + self.total, 4, 4))
            for item in self.items:
                item[4] = None
        ext = self._ext
        ext[:self.base] = ts_worlds
        for item in self.items:
            arr, parent_row, first, parent_was, version = item[:5]
            parent = None if parent_row is None else ts_worlds[parent_row]
            if version == arr.version and (parent is None or np.array_equal(parent, parent_was)):
                continue
            if len(item) < 6 or item[5].w.shape[1] < min(len(arr), CHUNK):
                item[5:] = [TRSWork(len(arr))]
            world_matrices(arr, parent, out=ext[first:first + len(arr)], work=item[5])
            item[3], item[4] = (None if parent is None else parent.copy()), arr.version
        return ext
