"""What cameras.json says about one view: OpenCV K, R, t and the glTF camera node, from a benzin camera.

The conventions and their math live in ``benzin.scene.camera_cv`` (pixel (0, 0) = centre of the
top-left pixel, so a centred camera has cx = (W - 1)/2; OpenCV axes x right, y down, z forward =
glTF/OpenGL axes flipped by F = diag(1, -1, -1)); this module only arranges them for a dataset:
``record`` is the per-view entry, ``project`` the OpenCV formula users apply to it.
"""

from __future__ import annotations

import math

import numpy as np

from ..scene.camera_cv import OPENCV_FROM_OPENGL

FLIP = OPENCV_FROM_OPENGL[:3, :3]  # glTF camera axes <-> OpenCV camera axes (its own inverse)


def is_orthographic(camera) -> bool:
    return hasattr(camera, "xmag")


def intrinsics(camera, size) -> np.ndarray | None:
    """The 3x3 OpenCV K of a perspective camera rendered at ``size`` = (W, H); None if orthographic."""
    return None if is_orthographic(camera) else camera.intrinsics(*size)


def opencv_extrinsics(camera) -> tuple:
    """(R, t): x_camera = R @ x_world + t in OpenCV camera axes."""
    return camera.opencv_extrinsics()


def project(K, R, t, points) -> np.ndarray:
    """OpenCV projection of world points (N, 3) -> (N, 3): pixel u, v and depth z."""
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
    K = intrinsics(camera, size)
    out = {
        "opencv": {"K": None if K is None else _rows(K), "R": _rows(R), "t": np.asarray(t, np.float64).tolist(),
                   "world_from_camera": _rows(camera.world_from_camera_opencv), "distortion": [0.0] * 5},
        "gltf": {"matrix": np.asarray(camera.world_from_view, np.float64).T.reshape(-1).tolist(),  # column-major
                 "camera": gltf_camera(camera)},
    }
    if K is not None:
        out["fov_deg"] = {"x": math.degrees(2 * math.atan(size[0] / 2 / K[0, 0])),
                          "y": math.degrees(2 * math.atan(size[1] / 2 / K[1, 1]))}
        if any(camera.principal_point_ndc):  # glTF cameras cannot say it: write it beside them
            out["gltf"]["principal_point_ndc"] = list(camera.principal_point_ndc)
    else:
        out["opencv"]["pixels_per_metre"] = [size[0] / (2 * camera.xmag), size[1] / (2 * camera.ymag)]
    return out
