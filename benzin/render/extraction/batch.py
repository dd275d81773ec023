"""One draw batch: consecutive draw records sharing one primitive and one pipeline permutation, and the
shader features it is drawn with. ``SceneGPU`` makes them (scene_gpu.py); the passes record them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...scene.model import FEATURE_SAMPLER_STATE, FEATURE_UNLIT, MODE_TRIANGLES
from .materials import uses_sampler_state
from .orm_pack import FEATURE_OCCLUSION_IN_MR, occlusion_in_mr


@dataclass
class Batch:
    """Consecutive draw records sharing one primitive and one pipeline permutation."""

    features: frozenset
    double_sided: bool
    mirrored: bool
    blend: bool
    first_index: int
    index_count: int
    base_vertex: int
    first_draw: int
    count: int
    center: np.ndarray  # model-space centre of the primitive (for back-to-front sorting)
    transmission: bool = False  # KHR_materials_transmission: drawn by the transmission pass, not the G-buffer
    mode: str = MODE_TRIANGLES  # "points" and "lines" are drawn by their own pass (passes/points_lines.py)
    # the material row every draw of the batch has (its passes read it through the material window:
    # passes/batch_material.py), None when its draws have several (entities whose poses animate materials)
    material_row: int | None = None

    @property
    def triangles(self) -> bool:
        return self.mode == MODE_TRIANGLES


def batch_features(mat, prim, samplers=(), images=()) -> frozenset:
    """The shader features of ``prim`` drawn with ``mat`` (``samplers``, ``images``: its model's): points and
    lines without normals are unlit."""
    f = mat.features(prim)
    if occlusion_in_mr(mat, images):
        f = f | {FEATURE_OCCLUSION_IN_MR}
    if uses_sampler_state(mat, samplers):
        f = f | {FEATURE_SAMPLER_STATE}
    if prim.mode != MODE_TRIANGLES and prim.normals is None:
        f = f | {FEATURE_UNLIT}
    return f
