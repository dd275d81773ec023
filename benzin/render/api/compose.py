"""The one scene-composition path: any input -> a World lit by a preset.

``render_to_png``, ``render_to_array``, ``render_outputs``, ``benzin render``, ``benzin view`` and the
sandbox (through ``options.build_scene``) all compose their scene here, so a model looks the same
whichever door it came in by.

Inputs (``scene``): a ``World`` (drawn as it is; what a preset adds is taken out again by
``Composition.release()``), or anything ``benzin.scene.as_model`` takes -- a path (``str`` /
``Path``), a ``Model`` (``mesh_from_arrays``, ``points_from_arrays``... return one), a
``trimesh.Trimesh`` / ``Scene`` / ``PointCloud`` / ``Path3D``. A model comes with its own
KHR_lights_punctual lights.

Lighting presets (``lighting=``):

- ``"default"``: the scene's own lights, plus the bundled sky (``venice_sunset_1k.hdr``) when the
  scene has no environment, plus the key light when it has no punctual or directional light;
- ``"studio"``: the same, but the key light is added whatever lights the scene has;
- ``"none"``: the scene's own lights and environment only (and ``env`` when one is given).

``env``: None (the preset decides), a path to an equirectangular .hdr/.exr (replaces the preset's
sky), or ``"none"`` (no environment at all). The key light is a directional light of
``KEY_LIGHT_LUX`` lux from the upper left, in front of the default camera (glTF conventions: the
direction it travels). With the bundled sky at intensity 1 and the neutral tonemapper at 0 EV this
exposes the Khronos sample models at a median mean pixel of ~150/255 (docs/guide.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from ...scene import DirectionalLight, Environment, ModelInstance, PointLight, PointLightArray, SpotLight, Transform
from ...scene import World, as_model, load_model
from ...scene.world_variants import apply_variant
from ...scene.model import Model
from ...scene.model_lights import add_model_lights
from .setup_file import rotation_towards

LIGHTING_PRESETS = ("default", "studio", "none")
KEY_LIGHT_LUX = 3.0
KEY_LIGHT_DIRECTION = (0.4, -1.0, -0.5)  # travels down, right and away from a camera in front of +z
SKY = "venice_sunset_1k.hdr"
LIGHT_TYPES = (PointLight, SpotLight, DirectionalLight, PointLightArray)


def bundled_sky() -> str:
    from .default_scene import asset_path

    return str(asset_path(SKY))


def key_light() -> DirectionalLight:
    return DirectionalLight((1.0, 1.0, 1.0), KEY_LIGHT_LUX, KEY_LIGHT_DIRECTION)


@dataclass
class Composition:
    """The composed world; ``model`` is the input's Model (None for a World). For a caller's World,
    ``release()`` deletes what the preset added and puts back what ``env`` replaced."""

    world: World
    model: object = None
    added: list = field(default_factory=list)  # entities the preset made
    removed: list = field(default_factory=list)  # (entity, Environment) taken out by ``env``

    def release(self):
        for e in self.added:
            if self.world.entity_exists(e):
                self.world.delete_entity(e, immediate=True)
        for e, c in self.removed:
            if self.world.entity_exists(e):
                self.world.add_component(e, c)
        self.added, self.removed = [], []


def check_lighting(lighting, argument: str = "lighting") -> str:
    if lighting not in LIGHTING_PRESETS:
        raise ConfigError(f"{argument} {lighting!r}: choose one of {', '.join(LIGHTING_PRESETS)}")
    return lighting


def _has_lights(world) -> bool:
    return any(any(True for _ in world.get_component(t)) for t in LIGHT_TYPES)


def _has_env(world) -> bool:
    return any(True for _ in world.get_component(Environment))


def add_file_lights(world: World, model: Model, owner: int | None = None):
    """Light entities for a model's KHR_lights_punctual lights.

    With ``owner`` (the model's entity) they are its children and follow its transform, its node
    animation and the KHR_animation_pointer values of its Pose (scene/model_lights.py). Without, the
    model is taken as placed at the world origin: point and spot lights sit at their node's world
    position; spot and directional lights point along the node's -Z (the extension's convention), as
    a Transform rotation or a direction.
    """
    if owner is not None:
        add_model_lights(world, model, owner)
        return
    for light_index, node_index in model.light_nodes:
        light = model.lights[light_index]
        m = model.nodes[node_index].world
        d = m[:3, :3] @ np.array([0.0, 0.0, -1.0])
        d = d / (np.linalg.norm(d) or 1.0)
        if light.type == "point":
            world.create_entity(Transform(translation=m[:3, 3].copy()),
                                PointLight(light.color, light.intensity, light.range))
        elif light.type == "spot":
            world.create_entity(Transform(translation=m[:3, 3].copy(), rotation=rotation_towards(d)),
                                SpotLight(light.color, light.intensity, light.range, light.inner_cone_angle,
                                          light.outer_cone_angle, tuple(d)))
        else:
            world.create_entity(DirectionalLight(light.color, light.intensity, tuple(d)))


def model_world(model) -> World:
    """A World holding ``model`` at the origin with its own KHR_lights_punctual lights (children of the
    model's entity: they follow its transform and animation)."""
    world = World()
    add_file_lights(world, model, world.create_entity(Transform(), ModelInstance(model)))
    return world


def compose(scene, lighting: str = "default", env=None, argument: str = "scene",
            allow_outside: bool = False, variant: str | None = None) -> Composition:
    """``scene`` (see the module docstring) -> a lit ``Composition``. ``allow_outside``: a model file's
    URIs may name files outside its folder (see load_model). ``variant``: the KHR_materials_variants
    variant to draw (ConfigError if the model has none of that name; a World's models are switched in
    place by scene.world_variants.apply_variant)."""
    check_lighting(lighting)
    if env is not None and not isinstance(env, str) and not hasattr(env, "__fspath__"):
        raise ConfigError(f"env must be a path or 'none', got {type(env).__name__}")
    if isinstance(scene, World):
        if variant is not None:
            apply_variant(scene, variant)
        comp = Composition(scene)
    else:
        if allow_outside and isinstance(scene, (str, Path)):
            model = load_model(scene, allow_outside=True)
        else:
            model = as_model(scene, argument)
        if variant is not None:
            model = model.with_variant(variant)
        comp = Composition(model_world(model), model=model)
    world = comp.world
    if env is not None:  # replaces the scene's environment; "none" removes it
        for e, c in list(world.get_component(Environment)):
            world.remove_component(e, Environment)
            comp.removed.append((e, c))
        if str(env).lower() != "none":
            comp.added.append(world.create_entity(Environment(str(env))))
    elif lighting != "none" and not _has_env(world):
        comp.added.append(world.create_entity(Environment(bundled_sky())))
    if lighting == "studio" or (lighting == "default" and not _has_lights(world)):
        comp.added.append(world.create_entity(key_light()))
    return comp


def scene_bounds(world):
    """(lo, hi) world-space box of every model in ``world`` (a unit box when empty)."""
    from ...scene import transforms
    from ...scene.pose import Pose
    from ...scene.pose_bounds import posed_bounds

    ts = transforms.update(world)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for e, (inst, _) in world.get_components(ModelInstance, Transform):
        pose = world.try_component(e, Pose)
        mlo, mhi = posed_bounds(pose) if pose is not None and pose.model is inst.model else inst.model.bounds()
        m = ts.world_matrix(e)
        corners = np.array([[x, y, z, 1.0] for x in (mlo[0], mhi[0]) for y in (mlo[1], mhi[1])
                            for z in (mlo[2], mhi[2])]) @ m.T
        lo, hi = np.minimum(lo, corners[:, :3].min(0)), np.maximum(hi, corners[:, :3].max(0))
    if not np.all(np.isfinite(lo)):
        lo, hi = -np.ones(3), np.ones(3)
    return lo, hi
