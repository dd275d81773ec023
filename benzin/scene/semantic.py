"""Semantic labels: what the renderer's ``semantic`` output names each surface.

An entity with a ``Semantic`` component labels every surface of its model: with ``by="entity"`` the
whole model gets ``label``; with ``by="node"``, ``"mesh"`` or ``"material"`` each surface gets the
name of its glTF node, mesh or material (``labels`` may rename those: ``{"Glass": "window"}``; a
name missing from ``labels`` is kept, unless ``label`` is set, which is then the fallback).
Entities without the component are unlabelled (semantic id 0, like the background).

Ids: a label with an explicit ``id`` keeps it; other labels get the smallest free id, in the order
the renderer first sees them (``Renderer.semantic_names`` holds the {id: label} map).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError

SEMANTIC_BY = ("entity", "node", "mesh", "material")


@dataclass
class Semantic:
    label: str | None = None
    by: str = "entity"
    labels: dict = field(default_factory=dict)
    id: int | None = None  # a fixed id for ``label`` (by="entity"), 1..2**32-1

    def __post_init__(self):
        if self.by not in SEMANTIC_BY:
            raise ConfigError(f"Semantic(by={self.by!r}): choose one of {', '.join(SEMANTIC_BY)}")
        if self.by == "entity" and not self.label:
            raise ConfigError("Semantic(label=...): a label is needed when by='entity'")
        if self.id is not None:
            if isinstance(self.id, bool) or not isinstance(self.id, int) or not 0 < self.id < 2 ** 32:
                raise ConfigError(f"Semantic(id={self.id!r}): an id must be an integer 1..2**32-1")
            if self.by != "entity":
                raise ConfigError("Semantic(id=...): a fixed id needs by='entity' (one label per entity)")
        if not isinstance(self.labels, dict):
            raise ConfigError(f"Semantic(labels=...): a dict of name -> label, got {type(self.labels).__name__}")


def draw_label(world, entity, model, mesh_instance, primitive) -> str | None:
    """The semantic label of one drawn primitive of ``entity`` (None: unlabelled)."""
    sem = world.try_component(entity, Semantic)
    if sem is None:
        return None
    if sem.by == "entity":
        return sem.label
    if sem.by == "node":
        node = model.nodes[mesh_instance.node] if 0 <= mesh_instance.node < len(model.nodes) else None
        name = node.name if node is not None and node.name else f"node {mesh_instance.node}"
    elif sem.by == "mesh":
        name = model.meshes[mesh_instance.mesh].name or f"mesh {mesh_instance.mesh}"
    else:
        mat = primitive.material
        name = (model.materials[mat].name if 0 <= mat < len(model.materials) else "") or f"material {mat}"
    return sem.labels.get(name, sem.label or name)


def instance_name(world, entity, model) -> str:
    """A readable name for the instance output's {id: name} map: the label or the model's name."""
    sem = world.try_component(entity, Semantic)
    if sem is not None and sem.by == "entity":
        return sem.label
    path = str(model.path)
    return (Path(path).stem or path).strip("<>")  # "<mesh>": the name of a model made from arrays
