"""The transform system: world matrices (and normal matrices) for every entity with a Transform.

Each update:
1. collect the (entity, Transform) rows; if the set of entities or any parent link changed, rebuild
   the hierarchy order (depth levels, parents before children);
2. mark dirty every transform that was assigned to / ``mark_dirty()``-ed, is new, or whose parent is
   dirty (propagated level by level, so a dirty parent dirties its whole subtree);
3. compose T·R·S for all dirty rows at once (:func:`compose_trs`, one vectorised call), then
   ``world = parent_world @ local`` per depth level with one batched ``np.matmul`` per level;
4. normal matrices (inverse-transpose of the 3x3) for the dirty rows, batched.

``version`` bumps whenever any matrix changed, so the renderer can skip buffer uploads.
A parent that is not an entity with a Transform (deleted, never had one) is treated as the world
root, so deleting a parent never crashes the frame; parent cycles raise ``ValueError``.
"""

from __future__ import annotations

import numpy as np

from .components import DirtyTransforms, Transform
from .ecs import Processor, World
from .mathutil import compose_trs, normal_matrices


class TransformSystem(Processor):
    def __init__(self):
        self.version = 0
        self.last_recomputed = 0  # how many entities the last update recomputed (tests/stats)
        self._row: dict[int, int] = {}
        self._entities = np.zeros(0, dtype=np.int64)
        self._parent_row = np.zeros(0, dtype=np.int64)
        self._levels: list[np.ndarray] = []
        self._world = np.zeros((0, 4, 4))
        self._normal = np.zeros((0, 3, 3))
        self._structure_key = None
        self._fast_key = None
        self._row_of_transform: dict[int, int] = {}
        self._rows: list = []
        self._dirty = DirtyTransforms()  # what changed in this system's world since the last update

    def process(self, dt: float) -> None:
        self.update(self.world)

    # -- results -------------------------------------------------------------------------------
    def world_matrix(self, entity: int) -> np.ndarray:
        """float64 4x4 world matrix of ``entity`` as of the last update (KeyError if unknown)."""
        return self._world[self._row[entity]].copy()

    def normal_matrix(self, entity: int) -> np.ndarray:
        """float64 3x3 inverse-transpose of the world matrix's upper 3x3."""
        return self._normal[self._row[entity]].copy()

    def matrices(self):
        """(entities, world (N,4,4), normal (N,3,3)) for bulk uploads; arrays are views."""
        return self._entities, self._world, self._normal

    # -- update --------------------------------------------------------------------------------
    def update(self, world: World) -> int:
        """Recompute dirty world matrices; returns how many entities were recomputed.

        Cost: O(1) when nothing changed, O(changed) Python work plus vectorised numpy otherwise; a
        structural change (entities, components, parents) rebuilds the hierarchy order.
        """
        pending = self._dirty.transforms
        fast_key = (world.uid, world.version, self._dirty.parent_changes)
        rebuilt = False
        if fast_key != self._fast_key:
            rows = list(world.get_component(Transform))
            for _, t in rows:
                self._dirty.watch(t)
            key = tuple((e, t.parent) for e, t in rows)
            if key != self._structure_key:
                self._rebuild(rows)
                self._structure_key = key
                rebuilt = True
            self._rows = rows
            self._row_of_transform = {id(t): i for i, (_, t) in enumerate(rows)}
            self._fast_key = fast_key
        rows = self._rows
        n = len(rows)
        if not rebuilt and not pending:
            self.last_recomputed = 0
            return 0
        dirty = np.zeros(n, dtype=bool)
        if rebuilt:
            dirty[:] = True  # rows moved; cheap enough to recompute all on structural change
        else:
            mine = [self._row_of_transform.get(id(t)) for t in list(pending)]
            mine = [i for i in mine if i is not None]  # others left this world
            if not mine:
                pending.clear()
                self.last_recomputed = 0
                return 0
            dirty[mine] = True
        # propagate down the hierarchy: level by level, a child is dirty if its parent is
        for level in self._levels[1:]:
            dirty[level] |= dirty[self._parent_row[level]]
        idx = np.nonzero(dirty)[0]
        self.last_recomputed = int(idx.size)
        if idx.size == 0:
            pending.clear()
            return 0
        comps = [rows[i][1] for i in idx]
        # concatenate + reshape: several times faster than np.stack for many small vectors
        local = compose_trs(
            np.concatenate([t.translation for t in comps]).reshape(-1, 3),
            np.concatenate([t.rotation for t in comps]).reshape(-1, 4),
            np.concatenate([t.scale for t in comps]).reshape(-1, 3),
        )
        local_full = np.empty((n, 4, 4))
        local_full[idx] = local
        for depth, level in enumerate(self._levels):
            sel = level[dirty[level]]
            if sel.size == 0:
                continue
            if depth == 0:
                self._world[sel] = local_full[sel]
            else:
                self._world[sel] = np.matmul(self._world[self._parent_row[sel]], local_full[sel])
        self._normal[idx] = normal_matrices(self._world[idx])
        for t in comps:
            object.__setattr__(t, "dirty", False)
        pending.clear()  # all of it was this world's and is recomputed, or has left the world
        self.version += 1
        return int(idx.size)

    def _rebuild(self, rows):
        n = len(rows)
        self._row = {e: i for i, (e, _) in enumerate(rows)}
        self._entities = np.array([e for e, _ in rows], dtype=np.int64)
        parent = np.full(n, -1, dtype=np.int64)
        for i, (_, t) in enumerate(rows):
            if t.parent is not None and t.parent in self._row:
                parent[i] = self._row[t.parent]
        depth = np.full(n, -1, dtype=np.int64)
        for i in range(n):  # iterative depth resolution with cycle detection
            path, on_path = [], set()  # the set: a list's `in` made a 100k-deep chain quadratic
            j = i
            while j != -1 and depth[j] < 0:
                if j in on_path:
                    raise ValueError(f"transform parent cycle through entity {int(self._entities[j])}")
                path.append(j)
                on_path.add(j)
                j = int(parent[j])
            d = -1 if j == -1 else depth[j]
            for k in reversed(path):
                d += 1
                depth[k] = d
        self._parent_row = parent
        self._levels = [np.nonzero(depth == d)[0] for d in range(int(depth.max()) + 1)] if n else []
        self._world = np.tile(np.eye(4), (n, 1, 1))
        self._normal = np.tile(np.eye(3), (n, 1, 1))


def update(world: World, system: TransformSystem | None = None) -> TransformSystem:
    """Run the transform system on ``world`` directly (without ``world.process``).

    Reuses the TransformSystem registered as a processor (or the one given), so dirty tracking
    carries over between calls; creates and registers one otherwise.
    """
    if system is None:
        system = world.get_processor(TransformSystem)
    if system is None:
        system = TransformSystem()
        world.add_processor(system, priority=1000)  # transforms before anything that reads them
    system.update(world)
    return system
