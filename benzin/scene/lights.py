"""Collecting the light components of a World into world-space records for the renderer.

Positions of point/spot lights come from the entity's world matrix (TransformSystem); spot and
directional lights point along their world rotation applied to -Z (KHR_lights_punctual), or along
their ``direction`` field when the entity has no Transform.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .components import DirectionalLight, PointLight, SpotLight, Transform
from .ecs import World
from .mathutil import normalize


@dataclass
class LightView:
    entity: int
    type: str  # "point" | "spot" | "directional"
    color: tuple
    intensity: float
    position: np.ndarray  # world space (zeros for directional)
    direction: np.ndarray  # unit, world space, the way the light travels (zeros for point)
    range: float | None = None
    inner_cone_angle: float = 0.0
    outer_cone_angle: float = 0.0
    shadow: bool = False  # the light asks to cast shadows


def _world(world: World, transforms, e):
    if world.try_component(e, Transform) is None:
        return None
    if transforms is not None:
        try:
            return transforms.world_matrix(e)
        except KeyError:
            pass
    return world.component_for_entity(e, Transform).local_matrix()


def gather_lights(world: World, transforms=None) -> list:
    """All lights as LightView, using ``transforms`` (a TransformSystem) for world matrices."""
    out = []
    minus_z = np.array([0.0, 0.0, -1.0])
    for typ, cls in (("point", PointLight), ("spot", SpotLight), ("directional", DirectionalLight)):
        for e, light in world.get_component(cls):
            m = _world(world, transforms, e)
            pos = np.zeros(3) if m is None or typ == "directional" else m[:3, 3].copy()
            if typ == "point":
                d = np.zeros(3)
            elif m is not None:
                d = normalize(m[:3, :3] @ minus_z)
            else:
                d = normalize(np.asarray(light.direction, dtype=np.float64))
            lv = LightView(entity=e, type=typ, color=tuple(light.color), intensity=float(light.intensity), position=pos,
                           direction=d,
                           range=getattr(light, "range", None), shadow=bool(getattr(light, "shadow", False)))
            if typ == "spot":
                lv.inner_cone_angle, lv.outer_cone_angle = light.inner_cone_angle, light.outer_cone_angle
            out.append(lv)
    return out
