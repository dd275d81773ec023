"""Camera intrinsics and extrinsics in the OpenCV and the glTF conventions, from a benzin camera.

glTF / OpenGL camera axes: x right, y up, looking down -z; the camera node's matrix is
world_from_camera (benzin's ``camera.world_from_view``). OpenCV: x right, y down, z forward, so
``R_cv = F @ R_view`` and ``t_cv = F @ t_view`` with F = diag(1, -1, -1), and a world point X maps to
pixel (u, v) = (K (R X + t)) / z.

Pixel coordinates follow OpenCV: integer values at pixel centres, (0, 0) the centre of the top-left
pixel. From the projection matrix P = clip_from_view (NDC x right, y up, rasterised with pixel
centres at half-integers of the framebuffer's corner-origin coordinates)::

    fx = W/2 * P[0,0]        cx = W/2 * (1 - P[0,2]) - 1/2
    fy = H/2 * P[1,1]        cy = H/2 * (1 + P[1,2]) - 1/2

so a centred camera has cx = (W - 1)/2, cy = (H - 1)/2 (not W/2, H/2: that is the corner-origin
convention). Skew is 0 and there is no distortion. Self-contained on purpose: when scene/camera.py
grows intrinsics of its own, ``record`` is the one function to switch over.
"""

from __future__ import annotations

import math

import numpy as np

FLIP = np.diag([1.0, -1.0, -1.0])  # glTF camera axes <-> OpenCV camera axes (its own inverse)


def is_orthographic(camera) -> bool:
    return hasattr(camera, "xmag")


def intrinsics(camera, size) -> np.ndarray | None:
    """The 3x3 OpenCV K of a perspective camera rendered at ``size`` = (W, H); None if orthographic."""
    if is_orthographic(camera):
        return None
    w, h = size
    p = np.asarray(camera.clip_from_view, np.float64)
    return np.array([[w / 2 * p[0, 0], 0.0, w / 2 * (1 - p[0, 2]) - 0.5],
                     [0.0, h / 2 * p[1, 1], h / 2 * (1 + p[1, 2]) - 0.5],
                     [0.0, 0.0, 1.0]])


def opencv_extrinsics(camera) -> tuple:
    """(R, t): x_camera = R @ x_world + t in OpenCV camera axes."""
    v = np.asarray(camera.view_from_world, np.float64)
    return FLIP @ v[:3, :3], FLIP @ v[:3, 3]


def project(K, R, t, points) -> np.ndarray:
    """OpenCV projection of world points (N, 3) -> pixels (N, 2) and depth z (N,) as (N, 3)."""
    x = np.asarray(points, np.float64).reshape(-1, 3) @ np.asarray(R).T + np.asarray(t)
    uv = x @ np.asarray(K).T
    return np.c_[uv[:, :2] / uv[:, 2:3], x[:, 2]]


def gltf_camera(camera) -> dict:
    """The camera as a glTF ``cameras[]`` entry."""
    if is_orthographic(camera):
        return {"type": "orthographic", "orthographic": {"xmag": camera.xmag, "ymag": camera.ymag,
                                                          "znear": camera.znear, "zfar": camera.zfar}}
    persp = {"yfov": camera.yfov, "aspectRatio": camera.aspect, "znear": camera.znear}
    if camera.zfar is not None:
        persp["zfar"] = camera.zfar
    return {"type": "perspective", "perspective": persp}


def _rows(m) -> list:
    return np.asarray(m, np.float64).tolist()


def record(camera, size) -> dict:
    """Everything cameras.json says about one view: OpenCV K, R, t and the glTF node + camera."""
    R, t = opencv_extrinsics(camera)
    world_from_cv = np.eye(4)
    world_from_cv[:3, :3], world_from_cv[:3, 3] = R.T, -R.T @ t
    K = intrinsics(camera, size)
    out = {
        "opencv": {"K": None if K is None else _rows(K), "R": _rows(R), "t": t.tolist(),
                   "world_from_camera": _rows(world_from_cv), "distortion": [0.0] * 5},
        "gltf": {"matrix": np.asarray(camera.world_from_view, np.float64).T.reshape(-1).tolist(),  # column-major
                 "camera": gltf_camera(camera)},
    }
    if K is not None:
        out["fov_deg"] = {"x": math.degrees(2 * math.atan(size[0] / 2 / K[0, 0])),
                          "y": math.degrees(2 * math.atan(size[1] / 2 / K[1, 1]))}
    else:
        out["opencv"]["pixels_per_metre"] = [size[0] / (2 * camera.xmag), size[1] / (2 * camera.ymag)]
    return out
