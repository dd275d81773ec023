"""Casters culled per shadow view: every draw's world-space bounding sphere against the view's planes.

The scene's draws are instanced batches (consecutive draw records); a view draws, per batch, only
its instances that pass, through a list of draw indices the shadow vertex shader reads
(``shadow_casters[instance_index]``), so 10,000 instances of one mesh are culled one by one and still
cost one draw call per view. Spheres are recomputed only when transforms or batches change, lists
only when a view's planes or the spheres change.
"""

from __future__ import annotations

import numpy as np

from ...scene.model import FEATURE_ALPHA_MASK


def draw_bounds(box_lo, box_hi, draw_world, draw_count: int):
    """Per draw, world space: (box centres (D, 3), box half sizes (D, 3), sphere radii (D,)).

    Each draw's model-space box (``SceneGPU.draw_bounds``: its primitive's, posed for a deformed
    draw) through its matrix: the exact box of the transformed box (|M| x half size) and the sphere
    around it, which the culling tests."""
    lo = np.asarray(box_lo, np.float64)[:draw_count]
    hi = np.asarray(box_hi, np.float64)[:draw_count]
    centre_local, half_local = (lo + hi) / 2, (hi - lo) / 2
    w = np.asarray(draw_world, np.float64).reshape(-1, 4, 4)[:draw_count]
    centres = np.einsum("dij,dj->di", w[:, :3, :3], centre_local) + w[:, :3, 3]
    half = np.einsum("dij,dj->di", np.abs(w[:, :3, :3]), half_local)
    return centres, half, np.linalg.norm(half, axis=1)


def scene_bounds(centres, half):
    """World AABB (lo, hi) of the draws' boxes, or None without any."""
    if len(centres) == 0:
        return None
    return (centres - half).min(0), (centres + half).max(0)


def caster_batches(batches):
    """The batches that cast: triangles, opaque, MASK (cut out in the shadow pass) and BLEND (a dithered
    share alpha of the texels, passes/shadow.py), KHR_materials_transmission ones as opaque (docs/shadows.md);
    points and lines cast none (screen-space sprites: no surface to cast, passes/points_lines.py)."""
    return [b for b in batches if b.triangles]


def visible(view, centres, radii) -> np.ndarray:
    """Boolean per draw: the sphere meets the view's frustum (and the light's reach)."""
    ok = np.ones(len(radii), bool)
    if view.planes is not None and len(radii):
        ok &= np.all(np.c_[centres, np.ones(len(radii))] @ view.planes.T >= -radii[:, None], axis=1)
    if view.reach is not None:
        pos, r = view.reach
        ok &= np.linalg.norm(centres - pos, axis=1) <= r + radii
    return ok


def draw_ranges(mask, batches):
    """[(batch, first index into the caster list, count)] for one view, and the view's draw indices."""
    idx = np.nonzero(mask)[0]
    ranges = []
    for b in batches:
        lo = np.searchsorted(idx, b.first_draw)
        hi = np.searchsorted(idx, b.first_draw + b.count)
        if hi > lo:
            ranges.append((b, int(lo), int(hi - lo)))
    return ranges, idx.astype(np.uint32)


def is_mask(batch) -> bool:
    return FEATURE_ALPHA_MASK in batch.features
