"""Cameras with reversed-Z projections for WebGPU (clip z in [0, 1]).

View space is right-handed, +Y up, looking down -Z (glTF camera convention). With ``n`` = znear,
``f`` = zfar and a view-space point at z (negative in front of the camera):

Perspective, ``c = 1 / tan(yfov / 2)``, ``(ox, oy)`` = ``principal_point_ndc`` (where the optical
axis meets the image, in NDC; (0, 0) = centred, the usual case)::

    clip_from_view = [[c/aspect, 0, -ox,       0        ],
                      [0,        c, -oy,       0        ],
                      [0,        0, n/(f-n),   n*f/(f-n)],
                      [0,        0, -1,        0        ]]

so NDC x = (c/aspect) x/(-z) + ox: an off-centre principal point shifts the image without changing
depth. Computer-vision intrinsics (fx, fy, cx, cy) and OpenCV extrinsics convert to and from these
parameters in :mod:`benzin.scene.camera_cv` (``from_intrinsics``, ``intrinsics``, ``to_dict``...).
    depth = z_clip / w_clip = n*(f + z) / ((f - n) * -z)     (1 at z = -n, 0 at z = -f)

Infinite far plane (``zfar=None``) is the limit f -> inf: row 2 becomes [0, 0, 0, n] and
``depth = n / -z``, which is 1 at the near plane and tends to 0 at infinity.

Orthographic (``xmag``, ``ymag`` are half extents, as in glTF)::

    clip_from_view = [[1/xmag, 0,      0,         0        ],
                      [0,      1/ymag, 0,         0        ],
                      [0,      0,      1/(f-n),   f/(f-n)  ],
                      [0,      0,      0,         1        ]]

Reversed-Z spreads float32 depth precision evenly in log space; the renderer clears depth to 0 and
uses the ``greater`` compare. All matrices are float64; the renderer casts when uploading.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from . import camera_cv as cv
from . import limits
from .mathutil import normalize
from .model import CameraDef


def _dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b) -> tuple:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _unit(v) -> tuple:
    """``v`` / |v| (hypot: no overflow for components up to float64's range; zero stays zero, as normalize)."""
    n = math.hypot(*v)
    return tuple(x / n for x in v) if n > 1e-300 else tuple(float(x) / 1e-300 for x in v)


def _box_corners(lo, hi) -> np.ndarray:
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


class _CameraBase:
    def __init__(self):
        self.world_from_view = np.eye(4)

    # -- placement ---------------------------------------------------------------------------
    @property
    def view_from_world(self) -> np.ndarray:
        return np.linalg.inv(self.world_from_view)

    @view_from_world.setter
    def view_from_world(self, m):
        self.world_from_view = np.linalg.inv(np.asarray(m, dtype=np.float64))

    @property
    def position(self) -> np.ndarray:
        return self.world_from_view[:3, 3].copy()

    @position.setter
    def position(self, p):
        self.world_from_view[:3, 3] = limits.vector(p, 3, "camera position", limits.MAX_COORDINATE)

    @property
    def forward(self) -> np.ndarray:
        """Unit viewing direction in world space (the view's -Z axis)."""
        return normalize(-self.world_from_view[:3, 2])

    @property
    def up(self) -> np.ndarray:
        return normalize(self.world_from_view[:3, 1])

    @property
    def right(self) -> np.ndarray:
        return normalize(self.world_from_view[:3, 0])

    def look_at(self, eye, target, up=(0.0, 1.0, 0.0)) -> None:
        """Place the camera at ``eye`` looking at ``target``; ``up`` picks the roll.

        If ``up`` is parallel to the view direction another axis is used, so it never NaNs.
        """
        # 3-vectors in Python floats (math): numpy's per-call overhead made this ~0.5 ms a call on a slow core,
        # paid per frame by an orbiting camera (CPU adapters, docs/benchmarks.md sixth round).
        eye = limits.vector(eye, 3, "look_at eye", limits.MAX_COORDINATE)
        tgt = limits.vector(target, 3, "look_at target", limits.MAX_COORDINATE)
        up = limits.vector(up, 3, "look_at up", nonzero=True)
        f = tuple(t - e for t, e in zip(tgt, eye))
        if math.hypot(*f) < 1e-12:
            f = tuple(-float(x) for x in self.world_from_view[:3, 2])
        f = _unit(f)
        up = _unit(up)
        if abs(_dot(f, up)) > 1 - 1e-9:
            up = (0.0, 0.0, 1.0) if abs(f[2]) < 0.9 else (1.0, 0.0, 0.0)
        r = _unit(_cross(f, up))
        u = _cross(r, f)
        self.world_from_view = np.array([[r[0], u[0], -f[0], eye[0]], [r[1], u[1], -f[1], eye[1]],
                                         [r[2], u[2], -f[2], eye[2]], [0.0, 0.0, 0.0, 1.0]])

    # -- derived matrices --------------------------------------------------------------------
    @property
    def view_from_clip(self) -> np.ndarray:
        return np.linalg.inv(self.clip_from_view)

    @property
    def clip_from_world(self) -> np.ndarray:
        return self.clip_from_view @ self.view_from_world

    @property
    def world_from_clip(self) -> np.ndarray:
        return self.world_from_view @ self.view_from_clip

    def project(self, points) -> np.ndarray:
        """World points (N, 3) -> NDC (N, 3): x, y in [-1, 1], depth in [0, 1] when visible."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        h = np.c_[p, np.ones(len(p))] @ self.clip_from_world.T
        return h[:, :3] / h[:, 3:4]

    # -- computer-vision conventions (benzin.scene.camera_cv) ---------------------------------
    @property
    def world_from_camera_opencv(self) -> np.ndarray:
        """Camera-to-world pose with OpenCV axes (x right, y down, z forward)."""
        return cv.opencv_pose_from_opengl(self.world_from_view)

    @world_from_camera_opencv.setter
    def world_from_camera_opencv(self, m):
        self.world_from_view = cv.opengl_pose_from_opencv(m)

    @property
    def camera_from_world_opencv(self) -> np.ndarray:
        """World-to-camera matrix with OpenCV axes: [R | t] for a rigid pose."""
        return cv.OPENCV_FROM_OPENGL @ self.view_from_world

    @camera_from_world_opencv.setter
    def camera_from_world_opencv(self, m):
        self.world_from_camera_opencv = np.linalg.inv(cv.checked_matrix("camera_from_world", m, (4, 4)))

    def opencv_extrinsics(self) -> tuple:
        """OpenCV (R (3, 3), t (3,)): x_cam = R x_world + t. The pose must be rigid (ConfigError otherwise)."""
        return cv.extrinsics_from_pose(self.world_from_camera_opencv)

    def set_opencv_extrinsics(self, R, t):
        """Place the camera from OpenCV extrinsics (world -> camera ``x_cam = R x_world + t``); returns self."""
        self.world_from_camera_opencv = cv.pose_from_extrinsics(R, t)
        return self

    def project_pixels(self, points, width: int, height: int) -> np.ndarray:
        """World points (N, 3) -> (N, 2) OpenCV pixel coordinates (u right, v down, (0, 0) = top-left pixel centre)."""
        return cv.pixels_from_ndc(self.project(points), width, height)

    def to_dict(self, width: int, height: int) -> dict:
        """JSON-ready projection, intrinsics and pose in both conventions (see camera_cv.camera_to_dict)."""
        return cv.camera_to_dict(self, width, height)

    def _view_basis(self, direction, up):
        f = normalize(np.asarray(direction, dtype=np.float64))
        up = normalize(np.asarray(up, dtype=np.float64))
        if abs(float(np.dot(f, up))) > 1 - 1e-9:
            up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        r = normalize(np.cross(f, up))
        return f, r, np.cross(r, f), up


class PerspectiveCamera(_CameraBase):
    """Reversed-Z perspective camera; ``zfar=None`` gives an infinite far plane."""

    def __init__(self, yfov: float = math.radians(60), aspect: float = 16 / 9, znear: float = 0.05,
                 zfar: float | None = None, principal_point_ndc=(0.0, 0.0)):
        super().__init__()
        # ranges whose projection matrix is finite and precise in float32 (benzin.scene.limits)
        self.yfov = limits.number(yfov, "PerspectiveCamera.yfov", limits.MIN_FOV, math.pi - limits.MIN_FOV)
        self.aspect = limits.number(aspect, "PerspectiveCamera.aspect", limits.MIN_ASPECT, limits.MAX_ASPECT)
        self.znear = limits.number(znear, "PerspectiveCamera.znear", limits.MIN_ZNEAR, limits.MAX_COORDINATE)
        self.zfar = None if zfar is None else limits.number(zfar, "PerspectiveCamera.zfar", self.znear,
                                                             limits.MAX_COORDINATE, lo_open=True)
        pp = limits.vector(principal_point_ndc, 2, "PerspectiveCamera.principal_point_ndc")
        self.principal_point_ndc = (float(pp[0]), float(pp[1]))

    @classmethod
    def from_intrinsics(cls, K, width: int, height: int, znear: float = 0.05, zfar: float | None = None):
        """The camera whose projection at width x height pixels is K (fx, fy, cx, cy; skew 0; OpenCV pixels)."""
        yfov, aspect, pp = cv.projection_from_intrinsics(*cv.split_intrinsics(K), width, height)
        return cls(yfov, aspect, znear, zfar, principal_point_ndc=pp)

    @classmethod
    def from_opencv(cls, K, R, t, width: int, height: int, znear: float = 0.05, zfar: float | None = None):
        """:meth:`from_intrinsics` placed by OpenCV extrinsics (x_cam = R x_world + t)."""
        return cls.from_intrinsics(K, width, height, znear, zfar).set_opencv_extrinsics(R, t)

    def intrinsics(self, width: int, height: int) -> np.ndarray:
        """K (3x3 float64) of this camera rendering width x height pixels (OpenCV pixel convention)."""
        f = cv.intrinsics_from_projection(self.yfov, self.aspect, self.principal_point_ndc, width, height)
        return cv.intrinsics_matrix(*f)

    @property
    def clip_from_view(self) -> np.ndarray:
        return self.projection()

    def projection(self, aspect: float | None = None) -> np.ndarray:
        """clip_from_view for a viewport of ``aspect`` (default: the camera's own); the camera is unchanged."""
        aspect = self.aspect if aspect is None else float(aspect)
        c = 1.0 / math.tan(self.yfov / 2)
        n = self.znear
        m = np.zeros((4, 4))
        m[0, 0] = c / aspect
        m[1, 1] = c
        m[0, 2], m[1, 2] = -self.principal_point_ndc[0], -self.principal_point_ndc[1]
        m[3, 2] = -1.0
        if self.zfar is None:
            m[2, 3] = n
        else:
            f = float(self.zfar)
            m[2, 2] = n / (f - n)
            m[2, 3] = n * f / (f - n)
        return m

    def frame_bounds(self, lo, hi, direction=(-1.0, -1.0, -1.0), up=(0.0, 1.0, 0.0), margin: float = 1.05) -> None:
        """Look along ``direction`` at the box [lo, hi] from the nearest distance showing all of it.

        For each corner with lateral offsets (x, y) and offset s along the view direction from the
        box centre, the camera distance d must satisfy |x| <= tan(hfov/2)(d+s) and
        |y| <= tan(yfov/2)(d+s), and d+s >= znear; d is the max of those bounds (times ``margin``).
        With an off-centre principal point (ox, oy) the half-widths are (1 - ox) tan(hfov/2) on the
        right and (1 + ox) tan(hfov/2) on the left (likewise in y): the box centre stays on the
        optical axis, not at the image centre.
        """
        ox, oy = self.principal_point_ndc
        if max(abs(ox), abs(oy)) >= 1:
            raise ValueError(f"frame_bounds: the principal point {self.principal_point_ndc} is outside the image")
        corners = _box_corners(lo, hi)
        center = corners.mean(axis=0)
        f, r, u, up = self._view_basis(direction, up)
        rel = (corners - center) * margin
        x, y, s = rel @ r, rel @ u, rel @ f
        ty = math.tan(self.yfov / 2)
        tx = ty * self.aspect
        wx = np.where(x > 0, 1 - ox, 1 + ox) * tx  # half-extent of the view on the corner's side
        wy = np.where(y > 0, 1 - oy, 1 + oy) * ty
        d = float(np.max(np.concatenate([np.abs(x) / wx - s, np.abs(y) / wy - s, self.znear * 1.01 - s])))
        if self.zfar is not None and d + float(s.max()) > self.zfar:
            self.zfar = (d + float(s.max())) * 1.01  # keep the far corners in front of the far plane
        self.look_at(center - f * d, center, up)


class OrthographicCamera(_CameraBase):
    """Reversed-Z orthographic camera; ``xmag``/``ymag`` are half the view width/height."""

    def __init__(self, xmag: float = 1.0, ymag: float = 1.0, znear: float = 0.0, zfar: float = 100.0):
        super().__init__()
        for name, v in (("xmag", xmag), ("ymag", ymag)):  # 1/mag must be finite in float32
            mag = limits.number(v, f"OrthographicCamera.{name}", -limits.MAX_COORDINATE, limits.MAX_COORDINATE)
            if abs(mag) < 1e-30:
                raise ConfigError(f"OrthographicCamera.{name} must not be (nearly) zero, got {v!r}")
        self.xmag, self.ymag = float(xmag), float(ymag)
        self.znear = limits.number(znear, "OrthographicCamera.znear", 0.0, limits.MAX_COORDINATE)
        self.zfar = limits.number(zfar, "OrthographicCamera.zfar", self.znear, limits.MAX_COORDINATE, lo_open=True)

    @property
    def aspect(self) -> float:
        return abs(self.xmag / self.ymag)

    @property
    def clip_from_view(self) -> np.ndarray:
        return self.projection()

    def projection(self, aspect: float | None = None) -> np.ndarray:
        """clip_from_view; ``aspect`` is ignored (an orthographic camera's extents are its own)."""
        n, f = self.znear, self.zfar
        m = np.zeros((4, 4))
        m[0, 0] = 1.0 / self.xmag
        m[1, 1] = 1.0 / self.ymag
        m[2, 2] = 1.0 / (f - n)
        m[2, 3] = f / (f - n)
        m[3, 3] = 1.0
        return m

    def frame_bounds(self, lo, hi, direction=(-1.0, -1.0, -1.0), up=(0.0, 1.0, 0.0), margin: float = 1.05) -> None:
        """Fit xmag/ymag (keeping the aspect) and the depth range to the box [lo, hi]."""
        corners = _box_corners(lo, hi)
        center = corners.mean(axis=0)
        f, r, u, up = self._view_basis(direction, up)
        rel = (corners - center) * margin
        x, y, s = np.abs(rel @ r).max(), np.abs(rel @ u).max(), rel @ f
        aspect = self.aspect
        ymag = max(y, x / aspect, 1e-9)
        self.xmag, self.ymag = ymag * aspect, ymag
        d = self.znear + float(-s.min()) + 1e-6
        self.zfar = max(self.zfar, d + float(s.max()) + 1e-6)
        self.look_at(center - f * d, center, up)


def from_gltf(camera: CameraDef, world_matrix, aspect: float | None = None):
    """Build a camera from a glTF camera and its node's world matrix.

    The file's aspectRatio wins; ``aspect`` (the viewport's) is used when the file has none. glTF
    says camera nodes should not be scaled, so scale is removed by normalising the axes.
    """
    w = np.asarray(world_matrix, dtype=np.float64)
    if camera.type == "orthographic":
        cam = OrthographicCamera(camera.xmag, camera.ymag, camera.znear, camera.zfar if camera.zfar else 100.0)
    else:
        cam = PerspectiveCamera(camera.yfov, camera.aspect or aspect or 16 / 9, camera.znear, camera.zfar)
    m = np.eye(4)
    m[:3, :3] = normalize(w[:3, :3].T).T
    m[:3, 3] = w[:3, 3]
    cam.world_from_view = m
    return cam


def camera_from_dict(d: dict):
    """The camera a :func:`camera_cv.camera_to_dict` dict describes (projection and OpenGL pose taken as written)."""
    if not isinstance(d, dict) or d.get("type") not in ("perspective", "orthographic"):
        raise ConfigError("camera: expected a dict with type 'perspective' or 'orthographic'")
    try:
        if d["type"] == "perspective":
            pp = d.get("principal_point_ndc", (0.0, 0.0))
            cam = PerspectiveCamera(d["yfov"], d["aspect"], d["znear"], d["zfar"], principal_point_ndc=pp)
        else:
            cam = OrthographicCamera(d["xmag"], d["ymag"], d["znear"], d["zfar"])
        cam.world_from_view = cv.checked_matrix("opengl.world_from_camera", d["opengl"]["world_from_camera"], (4, 4))
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"camera: missing or malformed entry {exc}") from None
    return cam


_CameraBase.from_gltf = staticmethod(from_gltf)
