"""The draws of posed entities: their model-space matrices from the Poses, a few numpy ops per pose block.

A posed draw's matrix is its node's posed matrix (``Pose.node_world``, times the instance's
EXT_mesh_gpu_instancing offset), or for a skinned draw the skin's anchor (a translation: the
deformation pass wrote the vertices in anchor space, and the skinned node's own transform is
ignored, glTF 2.0 3.7.3.2). All poses of a model share one ``PoseArrays`` block, so the matrices
of 100 animated characters are one gather per block, not a Python loop per entity; ``moved()`` is
one version comparison per block.
"""

from __future__ import annotations

import numpy as np


class _Block:
    def __init__(self, arrays):
        self.arrays = arrays
        self.draws, self.rows, self.nodes, self.offsets, self.anchors = [], [], [], [], []
        self.last = None  # versions when the matrices were last written


class PosedDraws:
    """``entries``: (pose, first draw, draw count, node, instance offsets (count, 4, 4) or None, anchor row or
    -1) per run of consecutive posed draws of one mesh instance (an EXT_mesh_gpu_instancing node's placements
    are one run: one entry, not one per placement)."""

    def __init__(self, entries=()):
        blocks = {}
        for pose, first, count, node, offsets, anchor in entries:
            b = blocks.setdefault(id(pose.arrays), _Block(pose.arrays))
            b.draws.append(np.arange(first, first + count, dtype=np.int64))
            b.rows.append(np.full(count, pose.row, np.int64))
            b.nodes.append(np.full(count, node, np.int64))
            plain = offsets is None or np.array_equal(offsets, np.broadcast_to(np.eye(4), offsets.shape))
            b.offsets.append((count, None if plain else offsets))
            b.anchors.append(np.full(count, anchor, np.int64))
        for b in blocks.values():
            b.draws, b.rows, b.nodes, b.anchors = (np.concatenate(x) for x in (b.draws, b.rows, b.nodes, b.anchors))
            if all(o is None for _, o in b.offsets):
                b.offsets = None  # plain mesh nodes: the posed node matrix as it is
            else:
                b.offsets = np.concatenate([np.broadcast_to(np.eye(4), (n, 4, 4)) if o is None else o
                                            for n, o in b.offsets]).astype(np.float64, copy=False)
            b.skinned = np.flatnonzero(b.anchors >= 0)
        self.blocks = list(blocks.values())
        self._rigs = list({id(b.arrays.rig): b.arrays.rig for b in self.blocks}.values())
        self._adoptions = self._adoption_key()

    def __bool__(self):
        return bool(self.blocks)

    def _adoption_key(self):
        return tuple(r.adoptions for r in self._rigs)

    def relayout(self) -> bool:
        """A pose moved to another block since this layout was made (the scene must be re-extracted)."""
        return self._adoption_key() != self._adoptions

    def moved(self) -> bool:
        """Whether any pose was recomputed since the last ``apply``."""
        return any(b.last is None or not np.array_equal(b.arrays.version, b.last) for b in self.blocks)

    def apply(self, local: np.ndarray) -> np.ndarray:
        """Write the posed draws' model-space matrices into ``local`` (D, 4, 4); returns it."""
        for b in self.blocks:
            a = b.arrays
            m = a.node_world[b.rows, b.nodes]
            if b.offsets is not None:
                m = np.matmul(m, b.offsets)
            if b.skinned.size:
                s = b.skinned
                m[s] = np.eye(4)
                m[s, :3, 3] = a.anchors[b.rows[s], b.anchors[s]]
            local[b.draws] = m
            b.last = a.version.copy()
        return local
