"""Local lights: which spot and point lights cast this frame, how large their tiles are, and their views.

Importance is screen-space: the share of the image the light's sphere of influence covers (its
range, or its cut-off radius, or the distance to the far side of the scene for unranged lights),
zero when that sphere is outside the camera's frustum. A light that asks (``shadow=True``) casts
when it covers any of the image; with ``important_lights = N`` the N lights with the largest
coverage x intensity cast too; at most ``max_lights`` in all, the most important first. The tile
side is TEXELS_PER_PIXEL x the side of the image share the light covers, rounded to a power of two
in [MIN_TILE, MAX_TILE] (each cube face as well); the atlas halves them all when they do not fit.

Spot lights look along their axis with a field of view of the outer cone plus a guard band of
filter texels; spots wider than WIDE_SPOT radians (a perspective tile would waste most texels, and
near 90 degrees breaks) are shadowed like point lights. Point lights use six cube faces with the
same guard band: face 2 * axis + (negative), the order common_shadow.wgsl picks them in.
"""

from __future__ import annotations

import numpy as np

from .views import CUBE, PERSPECTIVE, ShadowView, light_basis, perspective_projection, planes_from_clip, view_matrix

MIN_TILE = 64
MAX_TILE = 1024
TEXELS_PER_PIXEL = 1.0  # a shadow texel per pixel of the light's share of the image
WIDE_SPOT = 1.0  # radians of outer cone angle above which a spot light is shadowed with six faces
FACE_AXES = [np.array(a, np.float64) for a in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))]


def influence_radius(cull, positions, scene_lo, scene_hi) -> np.ndarray:
    """Per light (its ``cull`` radius, extraction/lights.cull_radius, 0 = never; float64 ``positions``):
    where it stops lighting (range or cut-off radius), else the far side of the scene."""
    pos = np.asarray(positions, np.float64)
    r = np.asarray(cull, np.float64)
    centre = (np.asarray(scene_lo) + np.asarray(scene_hi)) / 2
    reach = np.linalg.norm(pos - centre, axis=1) + np.linalg.norm(np.asarray(scene_hi) - scene_lo) / 2
    return np.where(r > 0, r, np.maximum(reach, 1e-6))


def screen_coverage(positions, radii, camera_view, camera_proj) -> np.ndarray:
    """Share of the image (0..1) each sphere covers: its projected disc over the image, 0 outside the frustum."""
    view = np.asarray(camera_view, np.float64)
    proj = np.asarray(camera_proj, np.float64)
    h = np.c_[positions, np.ones(len(positions))] @ view.T
    depth = -h[:, 2]
    ortho = abs(proj[3, 3] - 1.0) < 1e-12
    sides = planes_from_clip(proj @ view, ortho=True)[:4]  # x and y planes (ortho=True: no near-plane row)
    dist = np.c_[positions, np.ones(len(positions))] @ sides.T
    visible = np.all(dist >= -radii[:, None], axis=1) & (depth + radii > 0)
    scale = np.ones_like(depth) if ortho else 1.0 / np.maximum(depth, radii)
    rx, ry = radii * abs(proj[0, 0]) * scale, radii * abs(proj[1, 1]) * scale
    cover = np.minimum(np.pi * rx * ry / 4.0, 1.0)
    inside = np.linalg.norm(h[:, :3], axis=1) <= radii
    return np.where(inside, 1.0, np.where(visible, cover, 0.0))


def choose_lights(wants, coverage, brightness, important: int, limit: int) -> list:
    """Indices of the lights that cast this frame, most important first."""
    score = coverage * brightness
    order = np.argsort(-score, kind="stable")
    chosen = [int(i) for i in order[:important] if coverage[i] > 0]
    chosen += [int(i) for i in order if wants[i] and coverage[i] > 0 and int(i) not in chosen]
    chosen.sort(key=lambda i: -score[i])
    return chosen[:limit]


def tile_size(coverage: float, image_side: int, atlas: int) -> int:
    side = np.sqrt(max(coverage, 0.0)) * image_side * TEXELS_PER_PIXEL
    t = 2 ** int(np.round(np.log2(max(side, 1.0))))
    return int(np.clip(t, MIN_TILE, min(MAX_TILE, atlas // 2)))


def spot_view(position, direction, outer: float, radius: float, tile: int, guard: float, light: int) -> ShadowView:
    rot = light_basis(direction)
    half = np.tan(min(outer, WIDE_SPOT)) * tile / max(tile - 2 * guard, 1)
    near = max(radius * 1e-6, 1e-9)  # reversed-Z float depth: a tiny near plane costs no precision
    return _perspective(rot, position, half, near, tile, light)


def cube_views(position, radius: float, tile: int, guard: float, light: int) -> list:
    """A CUBE header (world-aligned axes: face selection) and the six face views."""
    near = max(radius * 1e-6, 1e-9)  # reversed-Z float depth: a tiny near plane costs no precision
    half = tile / max(tile - 2 * guard, 1)  # tan(45 degrees) plus the guard band
    head = ShadowView(CUBE, view_matrix(np.eye(3), position), np.eye(4), near, 0.0, half, tile=0, light=light)
    faces = []
    for axis in FACE_AXES:
        up = (0.0, 0.0, 1.0) if abs(axis[1]) > 0.5 else (0.0, 1.0, 0.0)
        faces.append(_perspective(light_basis(axis, up), position, half, near, tile, light))
    return [head] + faces


def _perspective(rot, position, half, near, tile, light) -> ShadowView:
    light_from_world = view_matrix(rot, position)
    proj = perspective_projection(1.0 / half, near)
    return ShadowView(PERSPECTIVE, light_from_world, proj, near, 0.0, half, tile=tile,
                      planes=planes_from_clip(proj @ light_from_world, ortho=False), light=light)


def light_views(cone, position, index: int, radius: float, tile: int, guard: float) -> list:
    """The ShadowViews of light ``index`` (its Spot record ``cone`` or None for a point light, float64
    ``position``): a spot tile or a cube."""
    pos = np.asarray(position, np.float64)
    spot = cone is not None
    # offset = u_outer x scale with u = 1 - cos(angle) (extraction/lights.spot_cone)
    u_out = float(cone["offset"]) / float(cone["scale"]) if spot else 2.0
    outer = 2.0 * float(np.arcsin(np.sqrt(np.clip(u_out / 2.0, 0.0, 1.0))))  # 1 - cos a = 2 sin^2(a / 2)
    if spot and outer <= WIDE_SPOT:
        views = [spot_view(pos, cone["direction"].astype(np.float64), outer, radius, tile, guard, index)]
    else:
        views = cube_views(pos, radius, tile, guard, index)
    for v in views:
        v.reach = (pos, float(radius))  # casters beyond the light's reach cannot shadow what it lights
    return views
