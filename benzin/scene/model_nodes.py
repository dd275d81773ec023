"""A model's flattened scene graph and what hangs on its nodes: the ``Node`` hierarchy, the ``MeshInstance``
placements of meshes (one node, or an EXT_mesh_gpu_instancing node's instances as one array), and the
KHR_lights_punctual ``Light`` and glTF ``CameraDef`` records. Plain numpy and dataclasses, like model.py
(which re-exports them: ``from benzin.scene.model import Node`` keeps working)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Light:
    """A KHR_lights_punctual light in glTF units: lux (directional) or candela (point/spot)."""

    type: str  # "directional" | "point" | "spot"
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float | None = None  # None = infinite
    inner_cone_angle: float = 0.0
    outer_cone_angle: float = np.pi / 4
    name: str = ""


@dataclass
class CameraDef:
    """A glTF camera."""

    type: str  # "perspective" | "orthographic"
    yfov: float = 0.8
    aspect: float | None = None
    znear: float = 0.01
    zfar: float | None = None  # None = infinite
    xmag: float = 1.0
    ymag: float = 1.0
    name: str = ""


@dataclass
class Node:
    """A node of the flattened hierarchy; ``world`` is its float64 world matrix in the model."""

    name: str
    parent: int  # -1 for roots
    local: np.ndarray  # (4, 4) float64
    world: np.ndarray  # (4, 4) float64
    mesh: int = -1
    camera: int = -1
    light: int = -1
    source: int = -1  # index of the node in the file (glTF /nodes/N); -1 for synthesized nodes
    skin: int = -1  # index into Model.skins
    morph_weights: np.ndarray | None = None  # (T,) float64, the node's weights (override the mesh's)
    trs: tuple | None = None  # rest (translation, rotation xyzw, scale) float64 when the file gives TRS


@dataclass
class MeshInstance:
    """Placements of a mesh: one node, or all EXT_mesh_gpu_instancing instances of a node at once.

    ``worlds`` holds the instances' (N, 4, 4) model-space matrices as one array (None for a plain
    node, placed by ``world``): a file may declare millions of instances, and one Python object per
    instance made a 397-byte file take minutes.
    """

    mesh: int
    world: np.ndarray  # (4, 4) float64, model space (the node's)
    node: int = -1
    worlds: np.ndarray | None = None  # (N, 4, 4) float64 instance matrices, model space; None = [world]

    @property
    def count(self) -> int:
        return 1 if self.worlds is None else int(self.worlds.shape[0])

    def matrices(self) -> np.ndarray:
        """(count, 4, 4) model-space matrices of every placement."""
        return self.world[None] if self.worlds is None else self.worlds

    @property
    def mirrored(self) -> bool:
        """True when the (node) transform flips handedness, so front faces wind clockwise."""
        return bool(np.linalg.det(self.world[:3, :3]) < 0)
