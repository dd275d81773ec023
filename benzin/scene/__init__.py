"""benzin.scene: the GPU-free scene layer (ECS, transforms, cameras, importers, procedural meshes).

It never imports ``benzin.render``; the renderer consumes :mod:`benzin.scene.model` structures.
"""

from __future__ import annotations

from ..errors import AssetError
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
from .model_input import GLTF_EXTENSIONS, as_model, load_model  # noqa: F401  (re-exported)
from .model import DEFAULT_MATERIAL, Image, Material, Mesh, Model, Primitive, Sampler, TextureRef, plain_material
from .pose import Pose
from .primitives import cube, model_from_primitives, quad, sphere_grid_model, uv_sphere
from .semantic import Semantic
from .transform_array import TransformArray
from .transforms import TransformSystem, update
from .trimesh_convert import model_from_trimesh

__all__ = [
    "AnimationState", "AnimationSystem", "Animator", "Pose",
    "AssetError", "Camera", "DEFAULT_MATERIAL", "DirectionalLight", "Environment", "FlyCameraController", "Image",
    "InputState", "LightView", "MESH_EXTENSIONS", "Material", "Mesh", "MissingComponentError", "Model", "ModelInstance",
    "OrthographicCamera", "PerspectiveCamera", "PointLight", "PointLightArray", "Primitive", "Processor",
    "SUPPORTED_EXTENSIONS", "Sampler", "Semantic", "SpotLight", "TextureRef", "Transform", "TransformSystem",
    "UnknownEntityError", "World", "as_model", "cube", "from_gltf", "gather_lights", "lines_from_arrays", "load_gltf",
    "load_mesh_file", "load_model", "mesh_from_arrays", "model_from_primitives", "model_from_trimesh", "plain_material",
    "points_from_arrays", "quad", "sphere_grid_model", "update", "uv_sphere",
]
