"""What the renderer asks of a scene's batches every frame (shader permutations per pass, which batches each
pass draws), worked out once per structure change: ``SceneGPU`` keeps one per ``structure_version``."""

from __future__ import annotations

from dataclasses import dataclass

from ...scene.model import FEATURE_EMISSIVE


@dataclass(frozen=True)
class BatchSummary:
    """The batch facts of one scene structure. Permutations are tuples of frozensets sorted by their
    sorted features (a stable plan key)."""

    opaque_permutations: tuple  # the material feature sets of the opaque batches
    blend_permutations: tuple  # the same for the BLEND batches (the transparent pass's)
    has_emissive: bool
    opaque_batches: list  # the opaque triangle batches (what SceneDraws records)
    transmission_permutations: tuple  # of the KHR_materials_transmission batches, opaque then BLEND ones
    point_line_batches: list  # the point and line batches (passes/points_lines.py)
    point_line_permutations: tuple  # sorted (mode, sorted features) of the point and line batches

    @classmethod
    def of(cls, batches) -> BatchSummary:
        def perms(blend, transmission=False):
            return tuple(sorted({b.features for b in batches
                                 if b.triangles and b.blend == blend and b.transmission == transmission},
                                key=sorted))

        lines_points = [b for b in batches if not b.triangles]
        return cls(opaque_permutations=perms(False), blend_permutations=perms(True),
                   has_emissive=any(FEATURE_EMISSIVE in b.features for b in batches),
                   opaque_batches=[b for b in batches if b.triangles and not b.blend and not b.transmission],
                   transmission_permutations=perms(False, True) + perms(True, True),
                   point_line_batches=lines_points,
                   point_line_permutations=tuple(sorted({(b.mode, tuple(sorted(b.features)))
                                                         for b in lines_points})))
