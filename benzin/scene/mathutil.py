"""Small float64 math helpers shared by the importers, the transform system and the cameras.

Everything is vectorised over a leading batch axis so that composing many transforms is a few
numpy calls instead of a Python loop per matrix. Quaternions are glTF order (x, y, z, w).
"""

from __future__ import annotations

import numpy as np


def quat_to_matrix(q) -> np.ndarray:
    """(..., 4) xyzw quaternions -> (..., 3, 3) rotation matrices.

    Standard unit-quaternion formula (glTF 2.0 spec, section 3.5.2 defers to it). Inputs are
    normalised first because files and user code often carry slightly denormalised rotations; a
    zero quaternion becomes the identity instead of NaNs.
    """
    q = np.asarray(q, dtype=np.float64)
    flat = q.reshape(-1, 4)
    out = np.empty((len(flat), 3, 3))
    TRSWork(len(flat)).rotation_into(flat, out)
    return out.reshape(q.shape[:-1] + (3, 3))


def compose_trs(t, r, s) -> np.ndarray:
    """(..., 3) translation, (..., 4) xyzw rotation, (..., 3) scale -> (..., 4, 4) matrices T·R·S.

    glTF 2.0 section 3.5.2: "TRS properties are converted to matrices and postmultiplied in the
    T * R * S order". Scaling the rotation's columns by s is exactly R @ diag(s), done without a
    matmul per entity (``TRSWork.compose_into``, which the bulk path calls with a kept workspace).
    """
    t = np.asarray(t, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    shape = np.broadcast_shapes(t.shape[:-1], r.shape[:-1], s.shape[:-1])
    n = int(np.prod(shape, dtype=np.int64))
    out = np.zeros((n, 4, 4))
    TRSWork(n).compose_into(np.broadcast_to(t, shape + (3,)).reshape(n, 3),
                            np.broadcast_to(r, shape + (4,)).reshape(n, 4),
                            np.broadcast_to(s, shape + (3,)).reshape(n, 3), out)
    return out.reshape(shape + (4, 4))


CHUNK = 8192  # rows per pass: the scratch rows stay in the CPU cache (measured best of 1k..32k)


class TRSWork:
    """T·R·S of many transforms in cache-sized chunks, without a temporary per operation.

    At 100,000 transforms, numpy's one-temporary-per-operation style streams ~40 arrays of 800 KB
    through memory (and page-faults each new block); here every step writes into kept rows of
    ``CHUNK`` values, so only the inputs and the output travel through memory.
    ``compose_into(t, r, s, out)`` fills all of ``out`` (n, 4, 4); ``rotation_into(q, out)`` out (n, 3, 3).
    """

    def __init__(self, n: int):
        c = max(1, min(int(n), CHUNK))
        self.w = np.empty((11, c))
        self.rot = np.empty((3, 3, c))
        self.ok = np.empty(c, bool)

    def _rotation(self, q, s=None):
        """The rotation of the chunk ``q`` (k, 4) (times column scales ``s`` (k, 3)): (3, 3, k) rows."""
        k = len(q)
        w, rot, ok = self.w[:, :k], self.rot[:, :, :k], self.ok[:k]
        x, y, z, qw, nn, inv, a, b, xx, yy, zz = w
        for i, dst in enumerate((x, y, z, qw)):
            np.copyto(dst, q[:, i])
        np.multiply(x, x, out=nn)
        for c in (y, z, qw):
            np.multiply(c, c, out=a)
            np.add(nn, a, out=nn)
        np.sqrt(nn, out=nn)
        np.greater(nn, 0.0, out=ok)
        inv.fill(0.0)
        np.divide(1.0, nn, out=inv, where=ok)
        for c in (x, y, z, qw):
            np.multiply(c, inv, out=c)
        np.logical_not(ok, out=ok)
        np.copyto(qw, 1.0, where=ok)  # a zero quaternion: the identity
        np.multiply(x, x, out=xx)
        np.multiply(y, y, out=yy)
        np.multiply(z, z, out=zz)

        def off(i, j, p, q2, add, u, v):  # 2 * (p*q2 +/- u*v)
            np.multiply(p, q2, out=a)
            np.multiply(u, v, out=b)
            (np.add if add else np.subtract)(a, b, out=rot[i, j])
            np.multiply(rot[i, j], 2.0, out=rot[i, j])

        def diag(i, u, v):  # 1 - 2 * (u + v)
            np.add(u, v, out=rot[i, i])
            np.multiply(rot[i, i], 2.0, out=rot[i, i])
            np.subtract(1.0, rot[i, i], out=rot[i, i])

        diag(0, yy, zz)
        off(0, 1, x, y, False, z, qw)
        off(0, 2, x, z, True, y, qw)
        off(1, 0, x, y, True, z, qw)
        diag(1, xx, zz)
        off(1, 2, y, z, False, x, qw)
        off(2, 0, x, z, False, y, qw)
        off(2, 1, y, z, True, x, qw)
        diag(2, xx, yy)
        if s is not None:
            for j in range(3):
                np.multiply(rot[:, j], s[:, j], out=rot[:, j])
        return rot

    def rotation_into(self, q, out):
        for lo in range(0, len(q), CHUNK):
            hi = min(lo + CHUNK, len(q))
            out[lo:hi] = self._rotation(q[lo:hi]).transpose(2, 0, 1)
        return out

    def compose_into(self, t, r, s, out):
        for lo in range(0, len(t), CHUNK):
            hi = min(lo + CHUNK, len(t))
            o = out[lo:hi]
            o[:, :3, :3] = self._rotation(r[lo:hi], s[lo:hi]).transpose(2, 0, 1)
            o[:, :3, 3] = t[lo:hi]
            o[:, 3, :3] = 0.0
            o[:, 3, 3] = 1.0
        return out


def normal_matrices(m) -> np.ndarray:
    """(..., 4, 4) or (..., 3, 3) -> (..., 3, 3) inverse-transpose of the upper 3x3.

    For columns a, b, c of M, M^-T has columns (b×c, c×a, a×b) / det(M). Using cross products keeps
    it vectorised and lets a singular matrix (a zero scale) degrade to the cofactor matrix rather
    than raising: normals are renormalised in the shader anyway.
    """
    m = np.asarray(m, dtype=np.float64)[..., :3, :3]
    a, b, c = m[..., :, 0], m[..., :, 1], m[..., :, 2]
    cof = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], axis=-1)
    det = np.einsum("...i,...i->...", a, cof[..., :, 0])
    safe = np.where(np.abs(det) > 1e-300, det, 1.0)
    return cof / safe[..., None, None]


def quat_from_euler(pitch: float, yaw: float, roll: float) -> np.ndarray:
    """Radians -> xyzw quaternion of R = Ry(yaw) · Rx(pitch) · Rz(roll).

    Yaw about +Y first (heading), then pitch about the local X, then roll about the local Z: the
    usual camera/character order for a +Y-up world.
    """
    def axis(ax, ang):
        q = np.zeros(4)
        q[ax] = np.sin(ang / 2)
        q[3] = np.cos(ang / 2)
        return q

    return quat_mul(quat_mul(axis(1, yaw), axis(0, pitch)), axis(2, roll))


def quat_to_euler(q) -> tuple:
    """Inverse of :func:`quat_from_euler` -> (pitch, yaw, roll) radians; pitch in [-pi/2, pi/2]."""
    m = quat_to_matrix(q)
    # R = Ry Rx Rz gives m[1,2] = -sin(pitch), m[0,2] = sin(yaw)cos(pitch), m[2,2] = cos(yaw)cos(pitch),
    # m[1,0] = cos(pitch)sin(roll), m[1,1] = cos(pitch)cos(roll).
    sp = -np.clip(m[1, 2], -1.0, 1.0)
    pitch = float(np.arcsin(sp))
    if abs(sp) < 1 - 1e-12:
        yaw = float(np.arctan2(m[0, 2], m[2, 2]))
        roll = float(np.arctan2(m[1, 0], m[1, 1]))
    else:  # gimbal lock: fold roll into yaw
        yaw = float(np.arctan2(-m[2, 0], m[0, 0]))
        roll = 0.0
    return pitch, yaw, roll


def quat_mul(a, b) -> np.ndarray:
    """Hamilton product a·b of xyzw quaternions (rotation b, then a)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ])


def normalize(v, eps=1e-300) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, eps)


def quat_from_matrix(m) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit xyzw quaternions (w >= 0).

    Shepperd's method: of the four ways to read q off the matrix (each is 4·q_k·q for one
    component k), take the one whose q_k is largest, so nothing is divided by a small number.
    """
    m = np.asarray(m, dtype=np.float64)
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    cands = np.stack([  # (4 candidates, ..., xyzw)
        np.stack([m21 - m12, m02 - m20, m10 - m01, 1 + m00 + m11 + m22], axis=-1),  # 4w·q
        np.stack([1 + m00 - m11 - m22, m01 + m10, m02 + m20, m21 - m12], axis=-1),  # 4x·q
        np.stack([m01 + m10, 1 - m00 + m11 - m22, m12 + m21, m02 - m20], axis=-1),  # 4y·q
        np.stack([m02 + m20, m12 + m21, 1 - m00 - m11 + m22, m10 - m01], axis=-1),  # 4z·q
    ])
    pivots = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22])
    pick = np.argmax(pivots, axis=0)
    q = normalize(np.take_along_axis(cands, pick[None, ..., None], axis=0)[0])
    return np.where(q[..., 3:4] < 0, -q, q)


def decompose_trs(m) -> tuple:
    """(..., 4, 4) affine matrices -> (translation, xyzw rotation, scale), the inverse of compose_trs.

    Exact for matrices built as T·R·S; a negative determinant goes into the x scale. A matrix with
    shear has no TRS form: callers keep such a matrix as it is unless an animation overrides it.
    """
    m = np.asarray(m, dtype=np.float64)
    t = m[..., :3, 3].copy()
    a = m[..., :3, :3]
    s = np.linalg.norm(a, axis=-2)
    s[..., 0] *= np.where(np.linalg.det(a) < 0, -1.0, 1.0)
    safe = np.where(np.abs(s) > 1e-300, s, 1.0)
    rot = a / safe[..., None, :]
    rot = np.where((np.abs(s) > 1e-300)[..., None, :], rot, np.eye(3))
    return t, quat_from_matrix(rot), s
