"""The built-in default scene: the thesis's second scene.

DamagedHelmet (bundled, CC BY 4.0) beside a material-sphere grid (metallic along x, roughness along
y), the thesis's 32x6 grid of 192 point lights (x = (i-16)*0.5, y = 0.2, z = (j-3)*0.5, intensity
4, range 4; here 0.35 cd, see below) each marked by a small emissive sphere, over a floor, under the bundled CC0 sky.
"""

from __future__ import annotations

import colorsys
from importlib import resources
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from ...scene import (
    Environment, ModelInstance, PerspectiveCamera, PointLightArray, Transform, World, load_model, quad,
    sphere_grid_model, uv_sphere,
)
from ...scene.model import Material, Mesh, MeshInstance, Model

MARKER_HUES = 8  # light markers share 8 emissive materials (one instanced draw each)
# --point-lights / --lights upper bound: 10,000 is the largest count the benchmarks measure; 10^7
# lights took > 3 GB and 40 s before the first frame.
MAX_GRID_LIGHTS = 10_000


def check_light_count(count, what: str = "light count") -> int:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 0 <= count <= MAX_GRID_LIGHTS:
        raise ConfigError(f"{what} must be an integer in 0..{MAX_GRID_LIGHTS}, got {count!r}")
    return int(count)


def asset_path(name: str) -> Path:
    return Path(str(resources.files("benzin.assets") / name))


def thesis_light_positions(count: int = 192) -> np.ndarray:
    """The thesis's grid, 32 lights per row, rows added symmetrically as ``count`` grows."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
        raise ConfigError(f"light count must be a non-negative integer, got {count!r}")
    rows = max(1, -(-count // 32))
    i = np.arange(count)
    x = (i % 32 - 16) * 0.5
    z = (i // 32 - rows // 2) * 0.5
    return np.stack([x, np.full(count, 0.2), z], axis=1)


def thesis_light_colors(count: int) -> np.ndarray:
    """A hue sweep along x (the marker materials use the same bins)."""
    hue_bin = (np.arange(count) % 32) * MARKER_HUES // 32
    palette = np.array([colorsys.hsv_to_rgb(h / MARKER_HUES, 0.65, 1.0) for h in range(MARKER_HUES)])
    return palette[hue_bin]


def light_grid(count: int = 192, intensity: float = 4.0, range_: float = 4.0) -> PointLightArray:
    return PointLightArray(thesis_light_positions(count), thesis_light_colors(count), intensity, range_)


def light_markers(count: int = 192, radius: float = 0.04) -> Model:
    """Small emissive spheres at the grid's light positions, one mesh and material per hue bin."""
    sphere = uv_sphere(radius, 8, 16)
    pos = thesis_light_positions(count)
    cols = thesis_light_colors(count)
    bins = (np.arange(count) % 32) * MARKER_HUES // 32
    meshes, materials, instances = [], [], []
    for b in range(MARKER_HUES):
        sel = np.nonzero(bins == b)[0]
        if sel.size == 0:
            continue
        prim = type(sphere)(**{**sphere.__dict__, "material": len(materials)})
        materials.append(Material(name=f"light {b}", base_color_factor=(0, 0, 0, 1), metallic_factor=0.0,
                                  roughness_factor=1.0,
                                  emissive_factor=tuple(cols[sel[0]]), emissive_strength=6.0))
        meshes.append(Mesh(f"marker {b}", [prim]))
        for k in sel:
            m = np.eye(4)
            m[:3, 3] = pos[k]
            instances.append(MeshInstance(len(meshes) - 1, m))
    return Model(path="light markers", meshes=meshes, materials=materials, instances=instances)


def floor_model(size: float = 60.0) -> Model:
    prim = quad(size, plane="xz")
    prim.material = 0
    mat = Material(name="floor", base_color_factor=(0.12, 0.12, 0.13, 1.0), metallic_factor=0.0, roughness_factor=0.45)
    return Model(path="floor", meshes=[Mesh("floor", [prim])], materials=[mat], instances=[MeshInstance(0, np.eye(4))])


def default_scene(light_count: int = 192, env: bool = True):
    """(world, camera): the default scene, framed for a 16:9 view."""
    world = World()
    helmet = load_model(asset_path("DamagedHelmet.glb"))
    world.create_entity(Transform(translation=np.array([-1.3, 1.05, 0.0]), scale=np.full(3, 0.9)),
                        ModelInstance(helmet))
    grid = sphere_grid_model(rows=5, cols=5, spacing=0.42, radius=0.17, base_color=(0.9, 0.55, 0.3, 1.0))
    world.create_entity(Transform(translation=np.array([1.35, 1.05, 0.0])), ModelInstance(grid))
    world.create_entity(Transform(), ModelInstance(floor_model()))
    if light_count > 0:
        # The thesis's grid; 0.35 cd instead of its 4 (its units were not photometric): 4 cd at 0.2 m
        # would light the floor to 100 lux under each light and wash the image out.
        world.create_entity(Transform(), light_grid(light_count, intensity=0.35))
        world.create_entity(Transform(), ModelInstance(light_markers(light_count)))
    if env:
        world.create_entity(Environment(asset_path("venice_sunset_1k.hdr"), intensity=1.0))
    camera = PerspectiveCamera(yfov=np.radians(45.0), aspect=16 / 9, znear=0.05)  # inside the fly camera's 45-120 deg
    camera.look_at((0.0, 1.55, 4.5), (0.0, 0.95, 0.0))
    return world, camera
