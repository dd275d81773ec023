"""A shadow view on the CPU: where a light looks from, its projection, its frustum planes, and the one
place a world position becomes a shadow-map position.

Every matrix is float64. Light space looks down -Z like every benzin view. Two projections, both
reversed-Z like the camera (stored depth 1 nearest the light, the atlas cleared to 0 = nothing):

- ortho (sun cascades): NDC depth = (far - dist) / (far - near), dist = -z in light space;
- perspective with an infinite far plane (spot lights, point-light cube faces): NDC depth = near / dist.

``light_from_camera_view`` is the shadow transform the lighting uses: composed here with the camera's
view so the shader goes straight from camera view space (small numbers near the eye, however far the
scene is from the origin) to light space: the translation between the two eyes is taken in float64
(``camera_relative.rebase``). The shadow pass's View (``render_view``
through ``uniforms.pack_view``) has the light's origin as its eye, so casters are drawn relative to it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..camera_relative import eye_position, rebase, relative_view

ORTHO, PERSPECTIVE, CUBE = 0, 1, 2  # ShadowView.kind (gpu_structs.SHADOW_VIEW)


def light_basis(forward, up_hint=(0.0, 1.0, 0.0)) -> np.ndarray:
    """3x3 rotation whose rows are the light's x, y, z axes in world space (it looks along ``forward``)."""
    f = np.asarray(forward, np.float64)
    f = f / np.linalg.norm(f)
    up = np.asarray(up_hint, np.float64)
    if abs(float(np.dot(f, up))) > 0.99:  # looking (almost) along the hint: another stable axis
        up = np.array([1.0, 0.0, 0.0]) if abs(f[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(f, up)
    x /= np.linalg.norm(x)
    y = np.cross(x, f)
    return np.stack([x, y, -f])


def view_matrix(rotation, origin) -> np.ndarray:
    """light_from_world: rotate (rows = light axes) about ``origin`` (world)."""
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = -rotation @ np.asarray(origin, np.float64)
    return m


def ortho_projection(half: float, near: float, far: float) -> np.ndarray:
    """Reversed-Z orthographic clip_from_light over x, y in [-half, half], depth [near, far]."""
    return np.array([[1 / half, 0, 0, 0], [0, 1 / half, 0, 0],
                     [0, 0, 1 / (far - near), far / (far - near)], [0, 0, 0, 1]], np.float64)


def perspective_projection(scale: float, near: float) -> np.ndarray:
    """Reversed-Z perspective with an infinite far plane; ``scale`` = 1 / tan(half field of view)."""
    return np.array([[scale, 0, 0, 0], [0, scale, 0, 0], [0, 0, 0, near], [0, 0, -1, 0]], np.float64)


@dataclass
class ShadowView:
    """One tile of the atlas: a sun cascade, a spot light, or one cube face of a point light."""

    kind: int  # ORTHO | PERSPECTIVE (a CUBE record heads a point light's six faces: no tile, see pack)
    light_from_world: np.ndarray  # 4x4
    clip_from_light: np.ndarray  # 4x4 (ortho_projection / perspective_projection)
    near: float
    far: float  # ortho only (perspective: infinite)
    half: float  # ortho: half extent (light units); perspective: tan(half field of view)
    tile: int = 0  # texels per side (set by the atlas)
    rect: tuple = (0, 0, 0, 0)  # x, y, w, h in atlas texels
    planes: np.ndarray | None = None  # (6, 4) world-space planes n.p + d >= 0 inside (caster culling)
    light: int = -1  # index of its light in the light buffer (-1: the sun)
    split: float = 0.0  # sun cascades: far view depth
    reach: tuple | None = None  # local lights: (position, radius) of the sphere the light lights

    @property
    def scale(self) -> float:
        return float(self.clip_from_light[0, 0])

    def texel(self) -> float:
        """World size of one texel: absolute (ortho) or per metre of distance from the light (perspective)."""
        return 2.0 * self.half / max(self.tile, 1)

    def render_view(self):
        """(view_from_world, clip_from_view) the shadow pass draws this tile with (``uniforms.pack_view``)."""
        return self.light_from_world, self.clip_from_light


def light_from_camera_view(light_from_world, camera_view_from_world) -> np.ndarray:
    """The shadow transform from the camera's view space, float64: camera view -> camera-relative
    (a rotation) -> relative to the light's eye (``camera_relative.rebase``: the eyes' difference in
    float64) -> light space. No large coordinate survives into the float32 record."""
    light = np.asarray(light_from_world, np.float64)
    cam = np.asarray(camera_view_from_world, np.float64)
    light_from_rel = rebase(relative_view(light), eye_position(light), eye_position(cam))
    return light_from_rel @ relative_view(cam).T  # rel_from_view: the inverse of a pure rotation


def planes_from_clip(clip_from_world, ortho: bool) -> np.ndarray:
    """World-space frustum planes (n, d), n.p + d >= 0 inside, from a reversed-Z clip_from_world (Gribb-Hartmann).

    x, y in [-w, w]; depth z/w in [0, 1] (ortho: both depth planes; perspective: the near plane only,
    the far plane is infinite and the caller adds a range plane)."""
    m = np.asarray(clip_from_world, np.float64)
    rows = [m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1]]
    if ortho:
        rows += [m[2], m[3] - m[2]]  # depth >= 0 (far), depth <= 1 (near)
    else:
        rows += [m[3] - m[2]]  # depth <= 1: in front of the near plane
    p = np.array(rows)
    n = np.linalg.norm(p[:, :3], axis=1, keepdims=True)
    return p / np.where(n > 0, n, 1.0)
