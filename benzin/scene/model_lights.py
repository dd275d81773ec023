"""A model file's KHR_lights_punctual lights as entities that follow their model: its entity's transform,
its node animation and the KHR_animation_pointer values of its Pose.

``add_model_lights(world, model, owner)`` makes one light entity per light node, its Transform a child
of ``owner`` (the entity with the ModelInstance) placed at the node's model-space matrix, plus a
``ModelLight`` saying where it comes from. ``update_model_lights(world)`` (the renderer calls it every
frame; free without ModelLights) re-places the lights of owners whose Pose moved, from
``Pose.node_world``, and sets colour, intensity, range and cone angles from ``Pose.pointers``;
it returns True when a light's values changed (the light buffer must be rewritten).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .components import DirectionalLight, PointLight, SpotLight, Transform
from .mathutil import decompose_trs
from .pose import Pose

_KINDS = {"point": PointLight, "spot": SpotLight, "directional": DirectionalLight}


@dataclass(eq=False)
class ModelLight:
    """On a light entity made from a model's light: its owner entity, ``Model.lights`` index and node."""

    owner: int
    light: int
    node: int
    version: int = -1  # the owner's Pose version last applied


def _placement(m):
    t, r, _ = decompose_trs(np.asarray(m, np.float64))  # lights are not scaled (KHR_lights_punctual)
    return t, r


def add_model_lights(world, model, owner: int) -> list:
    """Light entities for ``model``'s lights, children of entity ``owner``; returns them."""
    out = []
    for light_index, node_index in model.light_nodes:
        light = model.lights[light_index]
        t, r = _placement(model.nodes[node_index].world)
        if light.type == "point":
            comp = PointLight(light.color, light.intensity, light.range)
        elif light.type == "spot":
            comp = SpotLight(light.color, light.intensity, light.range, light.inner_cone_angle, light.outer_cone_angle)
        else:
            comp = DirectionalLight(light.color, light.intensity)
        out.append(world.create_entity(Transform(translation=t, rotation=r, parent=owner), comp,
                                       ModelLight(owner, light_index, node_index)))
    return out


def _apply_pointers(comp, light_index: int, pointers: dict) -> None:
    head = f"/extensions/KHR_lights_punctual/lights/{light_index}/"
    for p, v in pointers.items():
        if not p.startswith(head):
            continue
        key, v = p[len(head):], np.asarray(v, np.float64).reshape(-1)
        if key == "color":
            comp.color = tuple(float(x) for x in v)
        elif key == "intensity":
            comp.intensity = float(v[0])
        elif key == "range" and hasattr(comp, "range"):
            comp.range = float(v[0]) if np.isfinite(v[0]) and v[0] > 0 else None
        elif key == "spot/innerConeAngle" and isinstance(comp, SpotLight):
            comp.inner_cone_angle = float(v[0])
        elif key == "spot/outerConeAngle" and isinstance(comp, SpotLight):
            comp.outer_cone_angle = float(v[0])


def update_model_lights(world) -> bool:
    """Follow the owners' poses (see the module doc); True when a light's colour/intensity/range/cone changed."""
    changed = False
    for e, (ml, tr) in world.get_components(ModelLight, Transform):
        pose = world.try_component(ml.owner, Pose)
        if pose is None or pose.version == ml.version:
            continue
        ml.version = pose.version
        tr.translation, tr.rotation = _placement(pose.node_world[ml.node])
        for cls in _KINDS.values():
            comp = world.try_component(e, cls)
            if comp is not None:
                before = vars(comp).copy()
                _apply_pointers(comp, ml.light, pose.pointers)
                changed |= vars(comp) != before
    return changed
