"""benzin.scene: the GPU-free scene layer (ECS, transforms, cameras, importers, procedural meshes).

It never imports ``benzin.render``; the renderer consumes :mod:`benzin.scene.model` structures.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import AssetError
from .camera import OrthographicCamera, PerspectiveCamera, from_gltf
from .components import Camera, DirectionalLight, Environment, ModelInstance, PointLight, PointLightArray, SpotLight, Transform
from .ecs import MissingComponentError, Processor, UnknownEntityError, World
from .fly_camera import FlyCameraController, InputState
from .gltf import SUPPORTED_EXTENSIONS, load_gltf
from .lights import LightView, gather_lights
from .mesh_import import MESH_EXTENSIONS, load_mesh_file
from .model import Model
from .primitives import cube, quad, sphere_grid_model, uv_sphere
from .transforms import TransformSystem, update

GLTF_EXTENSIONS = (".gltf", ".glb")


def load_model(path, progress=None, scene: int | None = None) -> Model:
    """Load any supported model file by extension (.gltf/.glb via glTF, .obj/.ply/.stl/.off via trimesh)."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext not in GLTF_EXTENSIONS + MESH_EXTENSIONS:
        raise AssetError(p, None, f"unknown model file extension {ext or '(none)'!r}; supported: {', '.join(GLTF_EXTENSIONS + MESH_EXTENSIONS)}")
    if not p.is_file():
        raise AssetError(p, None, "file not found")
    if ext in GLTF_EXTENSIONS:
        return load_gltf(p, scene=scene, progress=progress)
    if scene not in (None, 0):
        raise AssetError(p, None, f"scene {scene} requested but {ext} files have one scene")
    return load_mesh_file(p, progress=progress)


__all__ = [
    "AssetError", "Camera", "DirectionalLight", "Environment", "FlyCameraController", "InputState", "LightView",
    "MESH_EXTENSIONS", "MissingComponentError", "Model", "ModelInstance", "OrthographicCamera", "PerspectiveCamera",
    "PointLight", "PointLightArray", "Processor", "SUPPORTED_EXTENSIONS", "SpotLight", "Transform", "TransformSystem", "UnknownEntityError",
    "World", "cube", "from_gltf", "gather_lights", "load_gltf", "load_mesh_file", "load_model", "quad",
    "sphere_grid_model", "update", "uv_sphere",
]
