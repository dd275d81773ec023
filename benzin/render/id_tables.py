"""The tables behind the instance and semantic outputs: draw record -> entity id, draw record -> label id.

The ids textures hold ``draw + 1`` per pixel (0 = background); these tables turn that into the
entity id (``instance``) or the semantic label id (``semantic``) on the CPU, so the G-buffer stores
one 32-bit id and both outputs cost one texture. Tables are rebuilt only when the scene's batches
change. Semantic ids are stable for the renderer's life: a ``Semantic(id=...)`` keeps its id, every
other label gets the smallest free id, in the order the renderer first sees it.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..scene.components import ModelInstance
from ..scene.semantic import Semantic, instance_name


class IdTables:
    def __init__(self):
        self.semantic_ids = {}  # label -> id, for the renderer's life
        self._key = None
        self.instance_table = np.zeros(1, np.uint32)
        self.semantic_table = np.zeros(1, np.uint32)
        self.instance_names = {}
        self.semantic_names = {}

    def _fixed_ids(self, world):
        for e, sem in world.get_component(Semantic):
            if sem.id is None:
                continue
            have = self.semantic_ids.get(sem.label)
            clash = next((l for l, i in self.semantic_ids.items() if i == sem.id and l != sem.label), None)
            if (have is not None and have != sem.id) or clash is not None:
                other = f"label {sem.label!r} already has id {have}" if clash is None else f"{clash!r} has id {sem.id}"
                raise ConfigError(f"Semantic(label={sem.label!r}, id={sem.id}) of entity {e}: {other}")
            self.semantic_ids[sem.label] = sem.id

    def update(self, world, scene):
        """Rebuild the tables for ``scene`` (a synced SceneGPU) when its batches changed."""
        key = (id(world), scene.structure_version)
        if key == self._key:
            return self
        self._fixed_ids(world)
        ids = []
        for label in scene.draw_labels:
            if label is None:
                ids.append(0)
                continue
            if label not in self.semantic_ids:
                taken = set(self.semantic_ids.values())
                self.semantic_ids[label] = next(i for i in range(1, len(taken) + 2) if i not in taken)
            ids.append(self.semantic_ids[label])
        self.instance_table = np.concatenate([[0], scene.draw_entities]).astype(np.uint32)
        self.semantic_table = np.concatenate([[0], ids]).astype(np.uint32)
        self.instance_names = {}
        for e in dict.fromkeys(int(x) for x in scene.draw_entities):
            inst = world.try_component(e, ModelInstance)
            self.instance_names[e] = instance_name(world, e, inst.model) if inst is not None else str(e)
        used = set(int(i) for i in ids)
        self.semantic_names = {i: l for l, i in sorted(self.semantic_ids.items(), key=lambda x: x[1]) if i in used}
        self._key = key
        return self
