"""The light-count benchmark's scenes: the constant-overlap field and its unranged variant.

The field: ``count`` point lights spread uniformly over a 64 m x 64 m floor at a height of 0.3 x their
range, the range chosen so that about ``OVERLAP`` lights reach any point of the floor away from its
edges: pi (r^2 - (0.3 r)^2) x count / 64^2 = OVERLAP. So the ideal cost per pixel is the same at every
count (1,000 lights of 6.8 m range, 1,000,000 of 0.21 m), and whatever grows with the count is overhead.
Intensity scales with r^2, so the image is as bright at every count. A 5 x 5 grid of spheres on the floor
adds occlusion edges and depth discontinuities; the camera looks across the field from 16 m up.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..render.api.default_scene import floor_model
from ..scene import ModelInstance, PerspectiveCamera, PointLightArray, Transform, World, sphere_grid_model
from .scenes import SceneSpec

FIELD = 64.0  # metres, side of the square the lights cover
OVERLAP = 32  # lights reaching a floor point (away from the edges)
HEIGHT = 0.3  # light height / range


def field_range(count: int) -> float:
    return math.sqrt(OVERLAP * FIELD * FIELD / (math.pi * (1.0 - HEIGHT * HEIGHT) * count))


def field_lights(count: int, seed: int = 1, ranged: bool = True) -> PointLightArray:
    """The field's lights; ``ranged=False`` gives them no range (KHR's infinite inverse square)."""
    rng = np.random.default_rng(seed)
    r = field_range(count)
    pos = np.column_stack([rng.uniform(-FIELD / 2, FIELD / 2, count), np.full(count, HEIGHT * r),
                           rng.uniform(-FIELD / 2, FIELD / 2, count)])
    colors = 0.35 + 0.65 * rng.random((count, 3))
    return PointLightArray(pos, colors, 0.25 * r * r, r if ranged else 0.0)


def field_camera() -> PerspectiveCamera:
    cam = PerspectiveCamera(yfov=math.radians(50.0), aspect=16 / 9, znear=0.1)
    cam.look_at((0.0, 16.0, 40.0), (0.0, 0.0, -8.0))
    return cam


def field_scene(count: int, ranged: bool = True) -> SceneSpec:
    t0 = time.perf_counter()
    world = World()
    spec = SceneSpec(f"field {count:,}{'' if ranged else ' unranged'}", world, field_camera(), count)
    floor = floor_model(FIELD)
    world.create_entity(Transform(), ModelInstance(floor))
    spheres = sphere_grid_model(rows=5, cols=5, spacing=FIELD / 6, radius=1.2, base_color=(0.8, 0.75, 0.7, 1.0))
    lying = Transform.from_euler(-math.pi / 2, 0.0, translation=np.array([0.0, 1.2, 0.0]))  # the XY grid on the floor
    world.create_entity(lying, ModelInstance(spheres))
    world.create_entity(Transform(), field_lights(count, ranged=ranged))
    spec.models += [("floor 64 m", "procedural"), ("spheres 5x5", "procedural")]
    spec.notes.append(f"{count:,} lights of range {field_range(count):.3f} m, {OVERLAP} reach each floor point")
    spec.load_s = time.perf_counter() - t0
    return spec


def one_point_scene(count: int) -> SceneSpec:
    """The field's floor and spheres with ``count`` lights at one point 0.5 m above the floor (range 2 m):
    every pixel near it sees all of them (a stiff case: the cost is honest, the sum exact)."""
    spec = field_scene(1)
    world = spec.world
    for e, _ in list(world.get_component(PointLightArray)):
        world.delete_entity(e, immediate=True)
    rng = np.random.default_rng(3)
    world.create_entity(Transform(), PointLightArray(np.tile([[0.0, 0.5, 0.0]], (count, 1)), rng.random((count, 3)),
                                                     2.0 / count, 2.0))
    spec.name, spec.lights = f"{count:,} lights at one point", count
    spec.notes = [f"{count:,} lights at (0, 0.5, 0), range 2 m, total intensity 2 cd"]
    return spec


def move_field(world: World, frame: int) -> int:
    """Every light of the field moves (a new positions array from numpy each frame)."""
    for _, arr in world.get_component(PointLightArray):
        pos = arr.positions.copy()
        pos[:, 0] += 0.01 * math.sin(0.1 * frame)
        arr.positions = pos
        return len(pos)
    return 0
