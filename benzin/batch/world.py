"""The World and render settings for one model under one lighting variation.

The model and its own KHR_lights_punctual lights hang below a root entity turned by minus the
environment rotation (see lighting.py); the environment and the setup file's lights stay in world
space. Cameras are turned with the root, so the image is the model seen by the recorded camera
under the rotated lighting.
"""

from __future__ import annotations

import copy

import numpy as np

from ..render.api import add_file_lights
from ..render.settings import RenderSettings
from ..render.api.setup_file import apply_lights, load_setup, rotation_towards
from ..scene import DirectionalLight, Environment, ModelInstance, Semantic, Transform, World
from ..scene.mathutil import quat_to_matrix
from .lighting import rotation_about_y


def settings_for(render: dict, variant, setup=None) -> RenderSettings:
    """The job's render block, then the setup file's look keys, then the variation's exposure."""
    s = RenderSettings(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in render.items()})
    if setup is not None:
        for key in ("ambient", "tonemap", "exposure", "background"):
            value = getattr(setup, key)
            if value is not None:
                setattr(s, key, value)
    if variant.exposure is not None:
        s.exposure = float(variant.exposure)
    return s.validated()


def pose_record(model, pose) -> dict | None:
    """How ``pose`` applies to ``model`` (for cameras.json): None when it has no animations.

    An animation the model lacks is a ConfigError (that model fails, the batch goes on).
    """
    if pose is None or not model.animations:
        return None
    from ..scene.animation import find_animation

    index = find_animation(model, pose.animation)
    return {"animation": model.animations[index].name, "index": index, "time": pose.time}


def posed(world, entity, model, pose) -> None:
    """Pose an animated model at ``pose.time`` (node animation, skins and morph targets: the renderer
    deforms on the GPU)."""
    rec = pose_record(model, pose)
    if rec is not None:
        from ..scene.animation import Animator

        Animator(world, entity, rec["index"]).set_time(pose.time)


def compose(model, variant, render: dict, pose=None, label: str | None = None, label_id: int | None = None):
    """(world, settings, root rotation 4x4) for ``model`` lit by ``variant`` (posed by ``pose``);
    ``label`` / ``label_id``: the model's semantic class and its dataset-wide id (the semantic output)."""
    setup = load_setup(variant.setup) if variant.setup else None
    world = World()
    q = np.asarray(rotation_about_y(-variant.env_rotation_deg))
    root = world.create_entity(Transform(rotation=q))
    entity = world.create_entity(Transform(parent=root), ModelInstance(model))
    if label:
        world.add_component(entity, Semantic(label, id=label_id))
    posed(world, entity, model, pose)
    before = set(world.entities())
    add_file_lights(world, model)
    for e in set(world.entities()) - before:  # the file's lights turn with the model
        t = world.try_component(e, Transform)
        if t is None:
            light = world.component_for_entity(e, DirectionalLight)
            world.add_component(e, Transform(rotation=rotation_towards(light.direction), parent=root))
        else:
            t.parent = root
    if setup is not None and setup.lights is not None:
        apply_lights(world, setup.lights)  # replaces the file's lights, as `benzin render --setup` does
    env = variant.env if variant.env is not None else (setup.env if setup is not None else None)
    if env is not None:
        world.create_entity(Environment(env, intensity=float(variant.env_intensity)))
    rot = np.eye(4)
    rot[:3, :3] = quat_to_matrix(q)
    return world, settings_for(render, variant, setup), rot


def placed(camera, root_rotation):
    """A copy of ``camera`` turned with the model's root (the recorded camera stays untouched)."""
    cam = copy.copy(camera)
    cam.world_from_view = np.asarray(root_rotation) @ np.asarray(camera.world_from_view, np.float64)
    return cam
