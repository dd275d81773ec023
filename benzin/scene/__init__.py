"""benzin.scene: the GPU-free scene layer (ECS, transforms, cameras, importers, procedural meshes).

It never imports ``benzin.render``; the renderer consumes :mod:`benzin.scene.model` structures.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import AssetError, ConfigError
from .animation import AnimationState, AnimationSystem, Animator
from .arrays import lines_from_arrays, mesh_from_arrays, points_from_arrays
from .camera import OrthographicCamera, PerspectiveCamera, from_gltf
from .components import (
    Camera, DirectionalLight, Environment, ModelInstance, PointLight, PointLightArray, SpotLight, Transform,
)
from .files import check_input_file
from .ecs import MissingComponentError, Processor, UnknownEntityError, World
from .fly_camera import FlyCameraController, InputState
from .gltf import SUPPORTED_EXTENSIONS, load_gltf
from .lights import LightView, gather_lights
from .mesh_import import MESH_EXTENSIONS, load_mesh_file
from .model import DEFAULT_MATERIAL, Image, Material, Mesh, Model, Primitive, Sampler, TextureRef, plain_material
from .pose import Pose
from .primitives import cube, model_from_primitives, quad, sphere_grid_model, uv_sphere
from .transform_array import TransformArray
from .transforms import TransformSystem, update
from .trimesh_convert import model_from_trimesh

GLTF_EXTENSIONS = (".gltf", ".glb")


def load_model(path, progress=None, scene: int | None = None, allow_outside: bool = False,
               max_decoded_bytes: int | None = None) -> Model:
    """Load any supported model file by extension (.gltf/.glb via glTF, .obj/.ply/.stl/.off via trimesh).

    ``allow_outside``: let a glTF's URIs name files outside its folder (refused by default).
    ``max_decoded_bytes``: the loading memory budget for this file (see benzin.scene.budget).
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext not in GLTF_EXTENSIONS + MESH_EXTENSIONS:
        raise AssetError(p, None, f"unknown model file extension {ext or '(none)'!r}; "
                                  f"supported: {', '.join(GLTF_EXTENSIONS + MESH_EXTENSIONS)}")
    check_input_file(p)
    if ext in GLTF_EXTENSIONS:
        return load_gltf(p, scene=scene, progress=progress, allow_outside=allow_outside,
                         max_decoded_bytes=max_decoded_bytes)
    if scene not in (None, 0):
        raise AssetError(p, None, f"scene {scene} requested but {ext} files have one scene")
    return load_mesh_file(p, progress=progress, max_decoded_bytes=max_decoded_bytes)


def as_model(obj, argument: str = "model") -> Model:
    """What a caller may hand benzin as "a model" -> :class:`Model`.

    A path (``str`` / ``os.PathLike``) is loaded with :func:`load_model`; a Model is returned as is;
    a ``trimesh.Trimesh`` / ``PointCloud`` / ``Path3D`` / ``Scene`` is converted
    (:func:`model_from_trimesh`). Anything else is a ConfigError naming ``argument``; raw arrays
    go through :func:`mesh_from_arrays`, :func:`points_from_arrays` or :func:`lines_from_arrays`.
    """
    if isinstance(obj, Model):
        return obj
    if isinstance(obj, (str, os.PathLike)):
        return load_model(obj)
    if type(obj).__module__.split(".")[0] == "trimesh":
        return model_from_trimesh(obj)
    hint = " (for arrays use mesh_from_arrays / points_from_arrays / lines_from_arrays)"
    hint = hint if hasattr(obj, "__array__") else ""
    raise ConfigError(f"{argument}: expected a file path, a benzin Model or a trimesh object, "
                      f"got {type(obj).__name__}{hint}")


__all__ = [
    "AnimationState", "AnimationSystem", "Animator", "Pose",
    "AssetError", "Camera", "DEFAULT_MATERIAL", "DirectionalLight", "Environment", "FlyCameraController", "Image",
    "InputState", "LightView", "MESH_EXTENSIONS", "Material", "Mesh", "MissingComponentError", "Model", "ModelInstance",
    "OrthographicCamera", "PerspectiveCamera", "PointLight", "PointLightArray", "Primitive", "Processor",
    "SUPPORTED_EXTENSIONS", "Sampler", "SpotLight", "TextureRef", "Transform", "TransformSystem", "UnknownEntityError",
    "World", "as_model", "cube", "from_gltf", "gather_lights", "lines_from_arrays", "load_gltf", "load_mesh_file",
    "load_model", "mesh_from_arrays", "model_from_primitives", "model_from_trimesh", "plain_material",
    "points_from_arrays", "quad", "sphere_grid_model", "update", "uv_sphere",
]
