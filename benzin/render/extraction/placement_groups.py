"""The draws of "an entity with N placements", grouped into batches: the rows it is drawn at (one entity's
row of the transform system, or a ``TransformArray``'s N rows) times its mesh instance's model-space
placements (one node, or an EXT_mesh_gpu_instancing node's (K, 4, 4) array), kept as arrays so a million
instances are a few numpy calls. ``SceneGPU._rebuild`` (scene_gpu.py) turns the groups into batches."""

from __future__ import annotations

import numpy as np

from ...scene.model import MODE_TRIANGLES
from ...scene.pose import instance_offsets
from ...scene.semantic import draw_label
from .deform_data import deform_of


def group_placements(groups, uid, ii, mi, model, rows, row_worlds, pose, world, entity):
    """Add the draws of mesh instance ``mi`` at each of ``rows`` (an entity's one row, or a TransformArray's
    n rows; ``row_worlds`` their (n, 4, 4) world matrices now) to the batch ``groups``: rows x the instance's
    k placements (one node, or an EXT_mesh_gpu_instancing node's (k, 4, 4) array), as arrays (millions
    of them must not be a Python loop), row-major, split by winding. ``pose`` only with one row.
    ``entity`` (of ``world``) owns them: the instance and semantic outputs' tables."""
    rest = mi.matrices()  # model-space placements as the file has them
    n, k = len(rows), len(rest)
    node_pose = pose if pose is not None and mi.node >= 0 else None
    offsets = instance_offsets(model, mi) if node_pose is not None else None
    # where the placements are at the pose of this rebuild (the draw matrices follow it every frame)
    now = rest if node_pose is None else np.matmul(pose.node_world[mi.node], offsets)
    draw_rows = np.repeat(np.asarray(rows, np.int64), k)
    draw_rest = rest if n == 1 else np.tile(rest, (n, 1, 1))
    flips = None
    for pi, prim in enumerate(model.meshes[mi.mesh].primitives):
        mat = model.material_for(prim)
        tri = prim.mode == MODE_TRIANGLES  # points and lines follow their node, undeformed
        deform = deform_of(pose, model, mi, prim) if node_pose is not None and tri else None
        skinned = deform is not None and deform[0] >= 0
        # Mirrored (negative determinant) draws wind clockwise: their own batch and pipeline. A skinned
        # draw is placed by its anchor (a translation), so only the entity's matrix can mirror it.
        if skinned:
            mirrored = np.repeat(np.linalg.det(row_worlds[:, :3, :3]) < 0, k)
        else:
            if flips is None:
                flips = (np.linalg.det(row_worlds[:, None, :3, :3] @ now[None, :, :3, :3]) < 0).reshape(-1)
            mirrored = flips
        for side in (False, True):
            mask = mirrored == side
            if not mask.any():
                continue
            whole = bool(mask.all())
            # a deformed primitive draws its pose's own copy: one batch per (pose, instance, primitive)
            key = (uid, mi.mesh, pi, side) + ((id(pose), ii) if deform is not None else ())
            groups.setdefault(key, []).append((
                draw_rows if whole else draw_rows[mask], draw_rest if whole else draw_rest[mask],
                prim.material, mat, prim, node_pose, mi, model, deform,
                None if offsets is None else (offsets if whole else offsets[mask]), entity,
                draw_label(world, entity, model, mi, prim)))
