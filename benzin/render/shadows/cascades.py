"""Sun cascades: the camera's depth range split into slices, each covered by one orthographic tile.

Fitting (float64 throughout):

1. the depth range is what the camera sees of the draws' boxes (``visible_draws_depth_range``):
   from its nearest depth to min(``distance``, its farthest), the far end quantised to 1/8 octave
   so it stays put while the camera moves;
2. splits: the practical split scheme (Zhang et al. 2006), ``lambda`` between uniform and logarithmic;
3. each slice is covered by its bounding sphere (rotation-invariant: its radius does not change as the
   camera turns, so the texel size stays fixed), unless the whole scene's bounding sphere is smaller:
   then that cascade is fitted to the scene and no further cascade is needed (small scenes use fewer);
4. the sphere's centre is snapped to whole texels in light space (stable edges under camera motion:
   the map content moves by whole texels only), and the tile grows by a guard band of filter texels;
5. depth range from the scene's extent towards the sun (every caster that can shadow the slice) to
   the far side of the slice.
"""

from __future__ import annotations

import numpy as np

from .views import ORTHO, ShadowView, light_basis, ortho_projection, planes_from_clip, view_matrix


def quantise_up(x: float, steps_per_octave: int = 8) -> float:
    """The smallest 2^(k/steps) >= x: a length that changes only when x moves by a step."""
    return float(2.0 ** (np.ceil(np.log2(max(x, 1e-30)) * steps_per_octave) / steps_per_octave))


def split_depths(near: float, far: float, count: int, lam: float) -> np.ndarray:
    """Far depth of each cascade (practical split scheme)."""
    i = np.arange(1, count + 1) / count
    log = near * (far / near) ** i
    uniform = near + (far - near) * i
    return lam * log + (1 - lam) * uniform


def _slice_corners(view_from_clip, near_depth: float, far_depth: float, ortho: bool) -> np.ndarray:
    """The 8 view-space corners of the camera frustum between view depths near_depth and far_depth."""
    out = []
    for x in (-1.0, 1.0):
        for y in (-1.0, 1.0):
            a = view_from_clip @ np.array([x, y, 1.0, 1.0])
            a = a[:3] / a[3]
            if ortho:
                b = view_from_clip @ np.array([x, y, 0.5, 1.0])
                b = b[:3] / b[3]
                d = b - a
                d = d / -d[2]  # per unit of depth
                out += [a + d * (z - -a[2]) for z in (near_depth, far_depth)]
            else:
                ray = a / -a[2]
                out += [ray * z for z in (near_depth, far_depth)]
    return np.array(out)


def slice_sphere(corners: np.ndarray):
    """A tight sphere around a frustum slice: centre on the segment between its end faces' centroids."""
    cn, cf = corners[0::2].mean(0), corners[1::2].mean(0)
    a = np.max(np.linalg.norm(corners[0::2] - cn, axis=1))
    b = np.max(np.linalg.norm(corners[1::2] - cf, axis=1))
    length = float(np.linalg.norm(cf - cn))
    t = 0.0 if length == 0 else float(np.clip((length * length + b * b - a * a) / (2 * length), 0.0, length))
    c = cn + (cf - cn) * (t / length if length else 0.0)
    return c, float(np.max(np.linalg.norm(corners - c, axis=1)))


def scene_depth_range(view_from_world, lo, hi):
    """(nearest, farthest) view depth of the scene box (negative when behind the camera)."""
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    z = -(corners @ np.asarray(view_from_world, np.float64).T)[:, 2]
    return float(z.min()), float(z.max())


_BOX_FACES = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))


def _clip(poly, plane):
    """Sutherland-Hodgman: the part of a convex polygon (list of 3-tuples) where plane . (p, 1) >= 0.
    Plain floats: a box face has a handful of vertices, where numpy's per-call cost would dominate."""
    a0, a1, a2, a3 = plane
    out = []
    n = len(poly)
    d = [a0 * p[0] + a1 * p[1] + a2 * p[2] + a3 for p in poly]
    for i in range(n):
        a, b, da, db = poly[i], poly[(i + 1) % n], d[i], d[(i + 1) % n]
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            t = da / (da - db)
            out.append((a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t))
    return out


def visible_depth_range(view_from_world, clip_from_view, znear, lo, hi):
    """(nearest, farthest) view depth of the part of the scene box inside the camera's frustum (its
    faces clipped by the side and near planes), or None when none of it is in view. The cascades cover
    this range, so no texel is spent on what the camera cannot see."""
    from .views import planes_from_clip

    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    v = (np.c_[corners, np.ones(8)] @ np.asarray(view_from_world, np.float64).T)[:, :3].tolist()
    planes = [tuple(p) for p in planes_from_clip(clip_from_view, ortho=True)[:4]] + [(0.0, 0.0, -1.0, -max(znear, 0.0))]
    depths = []
    for face in _BOX_FACES:
        poly = [tuple(v[i]) for i in face]
        for plane in planes:
            poly = _clip(poly, plane)
            if not poly:
                break
        depths.extend(-p[2] for p in poly)
    if not depths:
        return None
    return float(min(depths)), float(max(depths))


EXACT_BOXES = 4  # the largest boxes crossing the frustum's sides are clipped by it; the rest use corners


def visible_draws_depth_range(view_from_world, clip_from_view, znear, centres, half, radii):
    """(nearest, farthest) view depth of what the camera can see of the draws' boxes, or None.

    Tighter than the scene's box (empty space above a floor is no depth to cover): each draw whose
    sphere meets the frustum adds its box's range; the EXACT_BOXES largest of those crossing the
    frustum's sides are clipped by it (a floor reaching behind the camera), the others add their
    corners' depths (exact for a box wholly inside)."""
    from .views import planes_from_clip

    view = np.asarray(view_from_world, np.float64)
    sides = planes_from_clip(np.asarray(clip_from_view, np.float64) @ view, ortho=True)[:4]
    h = np.c_[centres, np.ones(len(centres))]
    depth = -(h @ view.T)[:, 2]
    seen = np.all(h @ sides.T >= -radii[:, None], axis=1) & (depth + radii > znear)
    idx = np.nonzero(seen)[0]
    if not len(idx):
        return None
    crossing = idx[np.any(h[idx] @ sides.T < radii[idx, None], axis=1) | (depth[idx] - radii[idx] < znear)]
    big = crossing[np.argsort(-radii[crossing], kind="stable")[:EXACT_BOXES]]
    lo_d, hi_d = np.inf, -np.inf
    for i in big:
        r = visible_depth_range(view, clip_from_view, znear, centres[i] - half[i], centres[i] + half[i])
        if r is not None:
            lo_d, hi_d = min(lo_d, r[0]), max(hi_d, r[1])
    rest = np.setdiff1d(idx, big)
    if len(rest):
        signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], np.float64)
        corners = centres[rest, None, :] + signs[None] * half[rest, None, :]
        d = -(np.c_[corners.reshape(-1, 3), np.ones(corners.shape[0] * 8)] @ view.T)[:, 2]
        lo_d, hi_d = min(lo_d, max(float(d.min()), znear)), max(hi_d, float(d.max()))
    return (lo_d, hi_d) if hi_d > lo_d else None


def fit_cascades(camera_view, camera_proj, znear: float, sun_direction, scene_lo, scene_hi, settings,
                 guard_texels: float, seen=None) -> list:
    """The sun's ShadowViews (one per cascade used) for a camera (view_from_world, clip_from_view);
    ``seen``: the visible depth range (default: the scene box's, clipped by the frustum)."""
    lo, hi = np.asarray(scene_lo, np.float64), np.asarray(scene_hi, np.float64)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.any(hi < lo):
        return []
    d = np.asarray(sun_direction, np.float64)
    d = d / np.linalg.norm(d)
    scene_c, scene_r = (lo + hi) / 2, max(float(np.linalg.norm(hi - lo)) / 2, 1e-9)
    ortho = abs(camera_proj[3, 3] - 1.0) < 1e-12 and abs(camera_proj[3, 2]) < 1e-12
    view_from_clip = np.linalg.inv(camera_proj)
    world_from_view = np.linalg.inv(camera_view)
    if seen is None:
        seen = visible_depth_range(camera_view, camera_proj, znear, lo, hi)
    if seen is None:
        return []  # no part of the scene is in view
    zmin, zmax = seen
    near = max(znear if znear > 0 else 1e-6 * scene_r, zmin)
    far = zmax if settings.distance <= 0 else min(zmax, settings.distance)
    if far <= 0:
        return []  # the whole scene is behind the camera
    near = min(max(near, far * 1e-6, 1e-9), far * 0.5)
    far = quantise_up(far)
    splits = split_depths(near, far, settings.cascades, settings.split_lambda)
    rot = light_basis(d)
    res = settings.resolution
    views, start = [], near
    for k, end in enumerate(splits):
        c_v, r = slice_sphere(_slice_corners(view_from_clip, start, end, ortho))
        c = (world_from_view @ np.append(c_v, 1.0))[:3]
        scene_fit = scene_r <= r
        if scene_fit:
            c, r = scene_c, scene_r
        r = quantise_up(r) * res / max(res - 2 * guard_texels, 1)  # room for the filter at the edge
        texel = 2 * r / res
        cl = rot @ c
        cl[:2] = np.round(cl[:2] / texel) * texel  # whole texels: no shimmering as the camera moves
        t_min = float(np.dot(scene_c, d)) - scene_r  # the scene's extent towards the sun
        t_max = min(float(np.dot(c, d)) + r, float(np.dot(scene_c, d)) + scene_r)
        origin = rot.T @ np.array([cl[0], cl[1], 0.0])
        origin = origin + d * (t_min - float(np.dot(origin, d)))
        depth = max(t_max - t_min, 1e-9) * (1 + 1e-3)
        light_from_world = view_matrix(rot, origin)
        proj = ortho_projection(r, 0.0, depth)
        view = ShadowView(ORTHO, light_from_world, proj, 0.0, depth, r, tile=res,
                          planes=planes_from_clip(proj @ light_from_world, ortho=True), split=float(end))
        views.append(view)
        if scene_fit:
            view.split = float(splits[-1])  # this tile holds the whole scene: the last cascade
            break
        start = end
    return views
