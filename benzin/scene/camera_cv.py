"""Computer-vision camera conventions <-> benzin's cameras: intrinsics K, OpenCV and OpenGL extrinsics.

Pixels (OpenCV): ``(u, v)`` with u to the right, v down, and **integer coordinates at pixel centres**:
pixel (0, 0) is the centre of the top-left pixel, so the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5]
and a centred principal point is ``cx = (W - 1) / 2``. ``np.indices`` of an image therefore gives the
(v, u) of each pixel directly. In WebGPU framebuffer coordinates a pixel centre is at ``u + 0.5``.

Intrinsics ``K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` (skew 0) map a point in OpenCV camera space
(x right, y down, z forward) to ``(u, v) = (fx x / z + cx, fy y / z + cy)``. With benzin's projection
(``PerspectiveCamera.clip_from_view``; c = 1/tan(yfov/2); ``(ox, oy)`` = ``principal_point_ndc``, the
NDC position of the optical axis, y up) the two agree when::

    fx = (c / aspect) W / 2        fy = c H / 2
    cx = (ox + 1) W / 2 - 1/2      cy = (1 - oy) H / 2 - 1/2

so ``yfov = 2 atan(H / (2 fy))``, ``aspect = (fy W) / (fx H)`` (W/H for square pixels),
``ox = 2 (cx + 1/2) / W - 1``, ``oy = 1 - 2 (cy + 1/2) / H``.

Extrinsics: OpenGL/glTF camera space is x right, y up, looking down -z (benzin's view space,
``world_from_view``); OpenCV camera space is x right, y down, z forward. The two differ by
``F = diag(1, -1, -1)`` (its own inverse): ``world_from_camera_cv = world_from_view @ F``.
OpenCV's ``(R, t)`` is world -> camera: ``x_cam = R x_world + t``, i.e. ``camera_from_world_cv = [R | t]``.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from ..errors import ConfigError

OPENCV_FROM_OPENGL = np.diag([1.0, -1.0, -1.0, 1.0])  # also OPENGL_FROM_OPENCV: F @ F = I
PIXEL_CONVENTION = "OpenCV: integer (u, v) at pixel centres, (0, 0) = centre of the top-left pixel, v down"
ROTATION_TOLERANCE = 1e-6  # |R^T R - I| and |det R - 1| allowed for a rotation read from elsewhere


def _size(width, height):
    for arg, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v <= 0:
            raise ConfigError(f"camera: {arg}: expected a positive integer of pixels, got {v!r}")
    return int(width), int(height)


def checked_matrix(arg, m, shape) -> np.ndarray:
    try:
        a = np.array(m, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"camera: {arg}: expected a {shape[0]}x{shape[1]} matrix of numbers, got {m!r}") from None
    if a.shape != shape:
        raise ConfigError(f"camera: {arg}: expected shape {shape}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"camera: {arg}: NaN or Inf in {a.tolist()}")
    return a


# -- intrinsics ---------------------------------------------------------------------------------
def intrinsics_matrix(fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    """K (3x3 float64) with zero skew."""
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]], dtype=np.float64)


def split_intrinsics(K) -> tuple:
    """K -> (fx, fy, cx, cy), checked: a 3x3 finite upper-triangular matrix, fx, fy > 0, skew 0.

    A K whose last row is ``[0, 0, s]`` with s > 0 is divided by s (a homogeneous scale).
    """
    k = checked_matrix("K", K, (3, 3))
    if k[2, 0] != 0 or k[2, 1] != 0 or k[1, 0] != 0 or not k[2, 2] > 0:
        raise ConfigError(f"camera: K: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], got {k.tolist()}")
    k = k / k[2, 2]
    if k[0, 1] != 0:
        raise ConfigError(f"camera: K: skew {k[0, 1]} is not supported (K[0][1] must be 0)")
    if not (k[0, 0] > 0 and k[1, 1] > 0):
        raise ConfigError(f"camera: K: focal lengths must be positive, got fx={k[0, 0]} fy={k[1, 1]}")
    return float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2])


def projection_from_intrinsics(fx, fy, cx, cy, width, height) -> tuple:
    """-> (yfov, aspect, (ox, oy)) of the PerspectiveCamera with these intrinsics at width x height."""
    w, h = _size(width, height)
    yfov = 2.0 * math.atan(h / (2.0 * fy))
    aspect = (fy * w) / (fx * h)
    return yfov, aspect, (2.0 * (cx + 0.5) / w - 1.0, 1.0 - 2.0 * (cy + 0.5) / h)


def intrinsics_from_projection(yfov, aspect, principal_point_ndc, width, height) -> tuple:
    """-> (fx, fy, cx, cy) in pixels (PIXEL_CONVENTION) of a perspective projection at width x height."""
    w, h = _size(width, height)
    c = 1.0 / math.tan(yfov / 2.0)
    ox, oy = principal_point_ndc
    return (c / aspect) * w / 2.0, c * h / 2.0, (ox + 1.0) * w / 2.0 - 0.5, (1.0 - oy) * h / 2.0 - 0.5


def pixels_from_ndc(ndc, width, height) -> np.ndarray:
    """(N, 2+) NDC x, y (y up) -> (N, 2) OpenCV pixel coordinates (u, v)."""
    w, h = _size(width, height)
    p = np.asarray(ndc, dtype=np.float64).reshape(len(ndc), -1)
    return np.stack([(p[:, 0] + 1.0) * w / 2.0 - 0.5, (1.0 - p[:, 1]) * h / 2.0 - 0.5], axis=1)


def ndc_from_pixels(uv, width, height) -> np.ndarray:
    """(N, 2) OpenCV pixel coordinates -> (N, 2) NDC x, y (y up); the inverse of :func:`pixels_from_ndc`."""
    w, h = _size(width, height)
    p = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    return np.stack([2.0 * (p[:, 0] + 0.5) / w - 1.0, 1.0 - 2.0 * (p[:, 1] + 0.5) / h], axis=1)


# -- extrinsics ---------------------------------------------------------------------------------
def check_rotation(R, arg: str = "R") -> np.ndarray:
    r = checked_matrix(arg, R, (3, 3))
    if np.abs(r.T @ r - np.eye(3)).max() > ROTATION_TOLERANCE or abs(np.linalg.det(r) - 1.0) > ROTATION_TOLERANCE:
        raise ConfigError(f"camera: {arg}: not a rotation (orthonormal with determinant +1): {r.tolist()}")
    return r


def opencv_pose_from_opengl(world_from_camera_gl) -> np.ndarray:
    """Camera-to-world pose: OpenGL/glTF axes (x right, y up, -z forward) -> OpenCV (x right, y down, z forward)."""
    return checked_matrix("world_from_camera", world_from_camera_gl, (4, 4)) @ OPENCV_FROM_OPENGL


def opengl_pose_from_opencv(world_from_camera_cv) -> np.ndarray:
    """Camera-to-world pose, OpenCV axes -> OpenGL/glTF axes (the same flip: F is its own inverse)."""
    return checked_matrix("world_from_camera", world_from_camera_cv, (4, 4)) @ OPENCV_FROM_OPENGL


def pose_from_extrinsics(R, t) -> np.ndarray:
    """OpenCV (R, t) (world -> camera) -> world_from_camera_cv (4x4): [R^T | -R^T t]."""
    r = check_rotation(R)
    t = checked_matrix("t", t, np.shape(t) if np.shape(t) in ((3,), (3, 1)) else (3,)).reshape(3)
    m = np.eye(4)
    m[:3, :3] = r.T
    m[:3, 3] = -(r.T @ t)
    return m


def extrinsics_from_pose(world_from_camera_cv) -> tuple:
    """world_from_camera_cv (a rigid pose) -> OpenCV (R (3, 3), t (3,)) with x_cam = R x_world + t."""
    m = checked_matrix("world_from_camera", world_from_camera_cv, (4, 4))
    if np.abs(m[3] - (0.0, 0.0, 0.0, 1.0)).max() > 0:
        raise ConfigError(f"camera: pose is not affine (last row {m[3].tolist()})")
    r = check_rotation(m[:3, :3].T, "pose rotation (a camera with scale or shear has no OpenCV extrinsics)")
    return r, -(r @ m[:3, 3])


# -- camera.json --------------------------------------------------------------------------------
def _rows(m) -> list:
    return np.asarray(m, dtype=np.float64).tolist()


def camera_to_dict(camera, width, height) -> dict:
    """A JSON-ready description of ``camera`` rendering width x height: projection, intrinsics (perspective),
    and the pose in both conventions. Floats are written as Python floats, which JSON round-trips exactly."""
    w, h = _size(width, height)
    gl = np.asarray(camera.world_from_view, dtype=np.float64)
    out = {
        "type": "perspective" if hasattr(camera, "yfov") else "orthographic",
        "width": w,
        "height": h,
        "znear": camera.znear,
        "zfar": camera.zfar,  # None (JSON null): infinite far plane
        "depth": "reversed-Z: NDC depth 1 at znear, 0 at zfar (or infinity); WebGPU clip z in [0, 1]",
        "clip_from_view": _rows(camera.clip_from_view),
        "opengl": {
            "axes": "x right, y up, -z forward (glTF)",
            "world_from_camera": _rows(gl),
            "camera_from_world": _rows(np.linalg.inv(gl)),
        },
    }
    cv = opencv_pose_from_opengl(gl)
    out["opencv"] = {"axes": "x right, y down, z forward", "world_from_camera": _rows(cv),
                     "camera_from_world": _rows(np.linalg.inv(cv))}
    try:
        r, t = extrinsics_from_pose(cv)
        out["opencv"].update(R=_rows(r), t=_rows(t))
    except ConfigError:
        out["opencv"].update(R=None, t=None)  # a scaled or sheared pose has no (R, t)
    if out["type"] == "perspective":
        fx, fy, cx, cy = intrinsics_from_projection(camera.yfov, camera.aspect, camera.principal_point_ndc, w, h)
        out.update(yfov=camera.yfov, aspect=camera.aspect, principal_point_ndc=list(camera.principal_point_ndc))
        out["intrinsics"] = {"fx": fx, "fy": fy, "cx": cx, "cy": cy, "skew": 0.0,
                             "K": _rows(intrinsics_matrix(fx, fy, cx, cy)), "pixels": PIXEL_CONVENTION}
    else:
        out.update(xmag=camera.xmag, ymag=camera.ymag)
    return out
