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
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    ident = np.zeros_like(q)
    ident[..., 3] = 1.0
    q = np.where(n > 0, q / np.where(n > 0, n, 1.0), ident)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - z * w)
    m[..., 0, 2] = 2 * (x * z + y * w)
    m[..., 1, 0] = 2 * (x * y + z * w)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - x * w)
    m[..., 2, 0] = 2 * (x * z - y * w)
    m[..., 2, 1] = 2 * (y * z + x * w)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def compose_trs(t, r, s) -> np.ndarray:
    """(..., 3) translation, (..., 4) xyzw rotation, (..., 3) scale -> (..., 4, 4) matrices T·R·S.

    glTF 2.0 section 3.5.2: "TRS properties are converted to matrices and postmultiplied in the
    T * R * S order". Scaling the rotation's columns by s is exactly R @ diag(s), done without a
    matmul per entity.
    """
    t = np.asarray(t, dtype=np.float64)
    s = np.asarray(s, dtype=np.float64)
    rot = quat_to_matrix(r)
    shape = rot.shape[:-2]
    m = np.zeros(shape + (4, 4))
    m[..., :3, :3] = rot * s[..., None, :]
    m[..., :3, 3] = t
    m[..., 3, 3] = 1.0
    return m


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
