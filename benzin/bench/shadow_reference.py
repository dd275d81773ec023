"""A CPU ray-traced shadow reference, and the renderer's shadowing measured against it.

``trace_reference(world, camera, size, light)`` casts one primary ray through every pixel centre
into the world's opaque triangles (trimesh's ray queries: Embree through ``embreex`` where it is
installed, else trimesh's own BVH, which needs ``rtree``), then shadow rays from each hit towards
the light: one (a hard shadow of a point or directional light) or ``samples`` stratified over the
light's disc (the sun's angular diameter, a sphere light's radius): the fraction that arrives is
the reference visibility, the penumbra of an area light.

``renderer_visibility`` measures benzin's own: the HDR image lit only by that light with shadows,
divided by the same image without (exact where the unshadowed image is not black: shading is
linear in the light), plus the renderer's depth so pixels whose primary hit differs from the
reference's (silhouettes) are left out.

``compare`` reports the share of pixels whose shadowing disagrees (visibility on the other side of
0.5), split into false shadows (acne, over-wide filters) and leaks (peter-panning, missing casters),
and the distance in pixels of the worst disagreement from the reference's shadow edge; with a soft
reference also the penumbra's mean and max absolute error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import ModelInstance
from ..scene import transforms as transform_system
from ..scene.model import MODE_TRIANGLES


@dataclass
class Light:
    """The light a reference is traced for: ``kind`` "sun" (``direction`` it travels), "point" or "spot"
    (``position``; a spot also ``direction`` and its ``outer`` cone half-angle); ``size``: the sun's
    angular diameter (radians) or a point/spot light's radius (m), 0 for a hard shadow."""

    kind: str
    direction: tuple = (0.0, -1.0, 0.0)
    position: tuple = (0.0, 0.0, 0.0)
    outer: float = np.pi
    size: float = 0.0


def world_triangles(world):
    """(vertices (N, 3) float64, faces (M, 3)) of every visible, non-BLEND triangle in world space (BLEND casts
    a shadow of opacity alpha, no binary visibility: the reference scenes have no BLEND surface)."""
    ts = transform_system.update(world)
    verts, faces, n = [], [], 0
    for e, inst in world.get_component(ModelInstance):
        if not inst.visible:
            continue
        m = ts.world_matrix(e)
        model = inst.model
        for mi in model.instances:
            w = m @ mi.world
            for prim in model.meshes[mi.mesh].primitives:
                if prim.mode != MODE_TRIANGLES or model.material_for(prim).alpha_mode == "BLEND":
                    continue
                p = np.asarray(prim.positions, np.float64) @ w[:3, :3].T + w[:3, 3]
                f = np.asarray(prim.indices, np.int64).reshape(-1, 3)
                verts.append(p)
                faces.append(f + n)
                n += len(p)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
    return np.concatenate(verts), np.concatenate(faces)


def intersector(vertices, faces):
    """A trimesh ray intersector (Embree where embreex is installed)."""
    import trimesh

    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    try:
        from trimesh.ray.ray_pyembree import RayMeshIntersector

        return RayMeshIntersector(mesh), mesh
    except Exception:  # noqa: BLE001  (no embreex: trimesh's own BVH, which needs rtree)
        from trimesh.ray.ray_triangle import RayMeshIntersector

        return RayMeshIntersector(mesh), mesh


def camera_rays(camera, size):
    """(origins (H*W, 3), unit directions) through every pixel centre, from two points on each ray;
    a perspective camera at the image's aspect ratio, as the renderer draws it."""
    from ..render.uniforms import camera_projection

    w, h = size
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = 1 - (np.arange(h) + 0.5) / h * 2
    xx, yy = np.meshgrid(x, y)
    world_from_clip = np.linalg.inv(camera_projection(camera, w / h) @ np.asarray(camera.view_from_world))
    pts = []
    for depth in (1.0, 0.5):
        p = np.stack([xx, yy, np.full_like(xx, depth), np.ones_like(xx)], -1).reshape(-1, 4) @ world_from_clip.T
        pts.append(p[:, :3] / p[:, 3:4])
    d = pts[1] - pts[0]
    return pts[0], d / np.linalg.norm(d, axis=1, keepdims=True)


def _first_hits(rt, origins, dirs):
    """(t per ray (inf where none), face index (-1 where none))."""
    loc, ray, tri = rt.intersects_location(origins, dirs, multiple_hits=False)
    t = np.full(len(origins), np.inf)
    face = np.full(len(origins), -1, np.int64)
    if len(ray):
        t[ray] = np.einsum("ij,ij->i", loc - origins[ray], dirs[ray])
        face[ray] = tri
    return t, face


def _disc_samples(count: int, seed: int = 1):
    """``count`` stratified points on the unit disc (concentric rings of a Fibonacci spiral)."""
    k = np.arange(count) + 0.5
    r = np.sqrt(k / count)
    a = k * 2.39996323 + seed
    return np.stack([r * np.cos(a), r * np.sin(a)], 1)


def _basis(d):
    d = d / np.linalg.norm(d)
    a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(d, a)
    u /= np.linalg.norm(u)
    return u, np.cross(d, u)


def trace_reference(world, camera, size, light: Light, samples: int = 1) -> dict:
    """The reference: per pixel ``hit`` (bool), ``position`` (world), ``normal`` (geometric, towards the
    camera), ``visibility`` (0..1; NaN where no hit), reshaped to (H, W)."""
    verts, faces = world_triangles(world)
    w, h = size
    out = {"hit": np.zeros((h, w), bool), "visibility": np.full((h, w), np.nan),
           "position": np.full((h, w, 3), np.nan), "normal": np.zeros((h, w, 3))}
    if len(faces) == 0:
        return out
    rt, mesh = intersector(verts, faces)
    o, d = camera_rays(camera, size)
    t, face = _first_hits(rt, o, d)
    hit = face >= 0
    p = o[hit] + d[hit] * t[hit, None]
    n = mesh.face_normals[face[hit]]
    n = np.where((np.einsum("ij,ij->i", n, d[hit]) > 0)[:, None], -n, n)  # towards the camera
    extent = float(np.linalg.norm(verts.max(0) - verts.min(0)))
    eps = 1e-5 * extent
    vis = np.zeros(len(p))
    offsets = _disc_samples(samples) if (light.size > 0 and samples > 1) else np.zeros((1, 2))
    for s in offsets:
        if light.kind == "sun":
            to = -np.asarray(light.direction, np.float64)
            to /= np.linalg.norm(to)
            u, v = _basis(to)
            dirs = np.tile(to + np.tan(light.size / 2) * (s[0] * u + s[1] * v), (len(p), 1))
            limit = np.full(len(p), np.inf)
        else:
            lp = np.asarray(light.position, np.float64)
            axis = lp - p
            if light.size > 0:  # a sphere light: its disc facing each receiver
                a = axis / np.maximum(np.linalg.norm(axis, axis=1, keepdims=True), 1e-30)
                helper = np.where(np.abs(a[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
                u = np.cross(a, helper)
                u /= np.linalg.norm(u, axis=1, keepdims=True)
                v = np.cross(a, u)
                axis = lp + light.size * (s[0] * u + s[1] * v) - p
            limit = np.linalg.norm(axis, axis=1)
            dirs = axis / np.maximum(limit, 1e-30)[:, None]
        dirs = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
        start = p + n * eps * np.sign(np.einsum("ij,ij->i", n, dirs))[:, None]
        ts, _ = _first_hits(rt, start, dirs)
        vis += (ts >= limit - 2 * eps).astype(np.float64)
    vis /= len(offsets)
    out["hit"] = hit.reshape(h, w)
    out["position"].reshape(-1, 3)[hit] = p
    out["normal"].reshape(-1, 3)[hit] = n
    out["visibility"].reshape(-1)[hit] = vis
    return out


def _light_components(world):
    from ..scene import DirectionalLight, PointLight, SpotLight

    return [c for cls in (DirectionalLight, PointLight, SpotLight) for _, c in world.get_component(cls)]


def renderer_visibility(renderer, world, camera, shadows="all", floor: float = 1e-3) -> dict:
    """benzin's visibility: (with shadows - lights off) / (without shadows - lights off), where the
    unshadowed light exceeds ``floor`` x its 90th percentile (emission and ambient cancel; shading is
    linear in the light; a percentile, so a specular glint does not raise the floor); and the world
    position of each pixel (from the depth buffer)."""
    s = renderer.settings
    mode = s.shadows
    images = {}
    lights = _light_components(world)
    saved = [c.intensity for c in lights]
    try:
        for m in (shadows, "none", "off"):
            s.shadows = "none" if m == "off" else m
            if m == "off":
                for c in lights:
                    c.intensity = 0.0
                renderer.invalidate_lights()
            renderer.render(world, camera, want_hdr=True)
            images[m] = renderer.read_hdr()[..., :3].astype(np.float64)
    finally:
        s.shadows = mode
        for c, i in zip(lights, saved):
            c.intensity = i
        renderer.invalidate_lights()
    depth = renderer.plan.texture("depth").read().astype(np.float64)
    base = images["off"]
    lit, unlit = images[shadows] - base, images["none"] - base
    luminance = unlit.sum(-1)
    positive = luminance[luminance > 0]
    ok = luminance > floor * max(float(np.percentile(positive, 90)) if positive.size else 0.0, 1e-30)
    vis = np.clip(np.where(ok, lit.sum(-1) / np.where(ok, luminance, 1.0), np.nan), 0.0, 1.0)
    h, w = depth.shape[:2]
    world_from_clip = np.linalg.inv(np.asarray(renderer_camera_clip(renderer, camera), np.float64))
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = 1 - (np.arange(h) + 0.5) / h * 2
    xx, yy = np.meshgrid(x, y)
    q = np.stack([xx, yy, depth.reshape(h, w), np.ones_like(xx)], -1) @ world_from_clip.T
    with np.errstate(divide="ignore", invalid="ignore"):
        pos = q[..., :3] / q[..., 3:4]
        # How far the depth buffer's rounding can move a pixel's position (reversed-Z perspective:
        # distance ~ 1 / depth, so an error e in depth moves it by distance * e / depth).
        step = DEPTH_STEP_ABSOLUTE if _depth_absolute(renderer.device) else DEPTH_STEP_RELATIVE * depth.reshape(h, w)
        dist = np.linalg.norm(pos - np.asarray(camera.world_from_view, np.float64)[:3, 3], axis=-1)
        pos_err = np.where(depth.reshape(h, w) > 0, dist * step / depth.reshape(h, w), np.inf)
    return {"visibility": vis, "position": np.where((depth.reshape(h, w) > 0)[..., None], pos, np.nan),
            "position_error": pos_err,
            "lit": images[shadows], "unlit": images["none"],
            "finite": bool(all(np.all(np.isfinite(i)) for i in images.values()))}


# depth32float's rounding: relative (2^-24 of the value, a few ulps allowed) where [0, 1] depth reaches
# the buffer directly; absolute where the backend goes through GL's [-1, 1] clip z (wgpu's GL backend:
# z' = 2z - w rounds away the small reversed-Z depths' low bits; measured ~5e-8 against Vulkan).
DEPTH_STEP_RELATIVE = 4 * 2.0 ** -24
DEPTH_STEP_ABSOLUTE = 4 * 2.0 ** -24


def _depth_absolute(device) -> bool:
    return "gl" in str(device.backend).lower()


def renderer_camera_clip(renderer, camera):
    from ..render.uniforms import camera_projection

    return camera_projection(camera, renderer.size[0] / renderer.size[1]) @ np.asarray(camera.view_from_world)


def edge_distance(mask_valid, ref_lit, pixels):
    """Distance (pixels) from each of ``pixels`` ((K, 2) row, col) to the nearest reference shadow edge."""
    edge = np.zeros_like(ref_lit)
    for axis in (0, 1):
        a = ref_lit & mask_valid
        b = np.roll(ref_lit, 1, axis) & np.roll(mask_valid, 1, axis)
        diff = mask_valid & np.roll(mask_valid, 1, axis) & (a != b)
        edge |= diff | np.roll(diff, -1, axis)
    e = np.argwhere(edge).astype(np.float64)
    if len(pixels) == 0:
        return np.zeros(0)
    if len(e) == 0:
        return np.full(len(pixels), np.inf)
    out = np.empty(len(pixels))
    for i in range(0, len(pixels), 256):
        chunk = pixels[i:i + 256].astype(np.float64)
        out[i:i + 256] = np.sqrt(((chunk[:, None, :] - e[None]) ** 2).sum(-1)).min(1) - 0.5
    return np.maximum(out, 0.0)


def compare(ours: dict, ref: dict, position_tolerance: float = 2e-3, threshold: float = 0.5) -> dict:
    """The renderer's shadowing against the reference (see the module docstring)."""
    ref_vis, vis = ref["visibility"], ours["visibility"]
    gap = np.linalg.norm(np.nan_to_num(ours["position"] - ref["position"], nan=np.inf), axis=-1)
    scale = np.nanmax(np.abs(ref["position"])) if np.any(ref["hit"]) else 1.0
    same_hit = gap <= position_tolerance * max(scale, 1e-30) + ours.get("position_error", 0.0)
    valid = ref["hit"] & np.isfinite(vis) & np.isfinite(ref_vis) & same_hit
    ref_lit, lit = ref_vis > threshold, vis > threshold
    bad = valid & (ref_lit != lit)
    n = int(valid.sum())
    dist = edge_distance(valid, ref_lit, np.argwhere(bad))
    soft = valid & (ref_vis > 0.02) & (ref_vis < 0.98)
    err = np.abs(np.where(valid, vis - ref_vis, 0.0))
    return {
        "pixels": n, "excluded_silhouette": int((ref["hit"] & ~same_hit).sum()),
        "excluded_unlit": int((ref["hit"] & same_hit & ~np.isfinite(vis)).sum()),
        "disagree_share": round(float(bad.sum()) / max(n, 1), 6),
        "false_shadow_share": round(float((bad & ref_lit).sum()) / max(n, 1), 6),
        "leak_share": round(float((bad & ~ref_lit).sum()) / max(n, 1), 6),
        "max_edge_distance_px": round(float(dist.max()), 3) if len(dist) else 0.0,
        "mean_abs_error": round(float(err[valid].mean()), 6) if n else None,
        "penumbra_pixels": int(soft.sum()),
        "penumbra_mean_abs_error": round(float(err[soft].mean()), 6) if soft.any() else None,
        "penumbra_max_abs_error": round(float(err[soft].max()), 6) if soft.any() else None,
        "finite": bool(ours.get("finite", True)),
    }
