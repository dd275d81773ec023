"""The shadow test scenes (issue #13), each lit by exactly one light, with what the reference needs.

- ``sphere_over_plane``: a sphere over a plane under the sun; ``sphere_umbra`` is the analytic
  shadow on the plane (the cylinder of rays towards the sun that the sphere blocks);
- ``spot_box_hole``: a spot light above a closed box whose lid has a square hole: the floor inside
  the box is dark but for the hole's lit image;
- ``point_room``: a point light inside a closed room with a box and a sphere: shadows on the floor,
  the walls and the ceiling (all six cube faces);
- ``helmet_floor``: DamagedHelmet on a floor under the sun;
- ``casters_grid``: N small cubes (one instanced batch) over a plane under the sun: many casters.

``scale`` multiplies every length (1 cm and 10 km scenes: the stiff cases); ``sun`` is the direction
the light travels.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..render.api.default_scene import asset_path
from ..scene import DirectionalLight, ModelInstance, PerspectiveCamera, PointLight, SpotLight, Transform, World
from ..scene import cube, load_model, quad, uv_sphere
from ..scene.diagnostics import quiet
from ..scene.model import Material
from ..scene.primitives import model_from_primitives
from .shadow_reference import Light


@dataclass
class ShadowCase:
    name: str
    world: World
    camera: PerspectiveCamera
    light: Light  # what the reference traces
    notes: list = field(default_factory=list)


def grey(value=0.8, double_sided=False, **kw) -> Material:
    return Material(base_color_factor=(value, value, value, 1.0), metallic_factor=0.0, roughness_factor=0.9,
                    double_sided=double_sided, **kw)


def add(world, prim, mat, translation=(0, 0, 0), scale=1.0, rotation=(0, 0, 0, 1)):
    prim.material = 0
    t = Transform(translation=np.asarray(translation, np.float64), rotation=np.asarray(rotation, np.float64),
                  scale=np.broadcast_to(np.asarray(scale, np.float64), (3,)).copy())
    return world.create_entity(t, ModelInstance(model_from_primitives([prim], [mat])))


def _camera(eye, target, scale, aspect=1.0, yfov=40.0):
    cam = PerspectiveCamera(yfov=np.radians(yfov), aspect=aspect, znear=1e-3 * scale)
    cam.look_at(np.asarray(eye) * scale, np.asarray(target) * scale)
    return cam


def _unit(v):
    v = np.asarray(v, np.float64)
    return v / np.linalg.norm(v)


SPHERE_CENTRE = np.array([0.0, 1.0, 0.0])
SPHERE_RADIUS = 0.5


def sphere_over_plane(sun=(0.3, -1.0, 0.2), scale=1.0, lux=3.0, eye=(0.0, 4.0, 5.0), segments=128, plane=12.0,
                      target=(0.0, 0.3, 0.0), offset=(0.0, 0.0, 0.0)) -> ShadowCase:
    """``offset`` (metres, float64) moves the whole scene, camera included: far-from-the-origin cases."""
    o = np.asarray(offset, np.float64)
    w = World()
    add(w, uv_sphere(SPHERE_RADIUS * scale, segments // 2, segments), grey(), SPHERE_CENTRE * scale + o)
    add(w, quad(plane * scale, plane="xz"), grey(), o)
    w.create_entity(DirectionalLight(intensity=lux, direction=tuple(_unit(sun))))
    cam = PerspectiveCamera(yfov=np.radians(40.0), aspect=1.0, znear=1e-3 * scale)
    cam.look_at(np.asarray(eye, np.float64) * scale + o, np.asarray(target, np.float64) * scale + o)
    return ShadowCase("sphere over plane", w, cam, Light("sun", tuple(_unit(sun))))


def sphere_umbra(points, sun, scale=1.0) -> np.ndarray:
    """Analytic: is each plane point (N, 3) in the sphere's shadow (its ray to the sun meets the sphere)?"""
    d = _unit(sun)
    c = SPHERE_CENTRE * scale
    rel = c - np.asarray(points, np.float64)
    along = rel @ -d
    perp = np.linalg.norm(rel - np.outer(along, -d), axis=-1)
    return (along > 0) & (perp < SPHERE_RADIUS * scale)


def sphere_metrics(ours, ref, sun, scale=1.0, band=2.5) -> dict:
    """The renderer's visibility (``shadow_reference.renderer_visibility``) on the plane against the
    analytic umbra: pixels whose shadowing disagrees, the farthest of them from the umbra's edge
    (pixels), and outside ``band`` pixels of the edge the lit pixels not fully lit (acne) and the
    umbra pixels not fully dark (leaks, peter-panning)."""
    from .shadow_reference import edge_distance

    p = ref["position"]
    y = np.nan_to_num(ours["position"][..., 1], nan=1e30)
    on_plane = ref["hit"] & (np.abs(p[..., 1]) < 1e-4 * scale) & np.isfinite(ours["visibility"]) & (
        np.abs(y) < 1e-3 * scale + ours.get("position_error", 0.0))
    umbra = np.zeros(on_plane.shape, bool)
    umbra[on_plane] = sphere_umbra(p[on_plane], sun, scale)
    lit_ref = on_plane & ~umbra
    vis = ours["visibility"]
    wrong = on_plane & ((vis < 0.5) != umbra)
    dist = edge_distance(on_plane, lit_ref, np.argwhere(wrong))
    far = np.zeros(on_plane.shape, bool)
    far[on_plane] = edge_distance(on_plane, lit_ref, np.argwhere(on_plane)) > band
    return {"plane": int(on_plane.sum()), "umbra": int(umbra.sum()), "wrong": int(wrong.sum()),
            "max_edge_px": float(dist.max()) if len(dist) else 0.0,
            "acne": int((far & lit_ref & (vis < 0.99)).sum()), "leak": int((far & umbra & (vis > 0.01)).sum())}


def spot_box_hole(scale=1.0, cd=40.0) -> ShadowCase:
    """A 2 m box (walls 0.1 m thick) on a floor, a 0.5 m hole in its lid, a spot light 1.5 m above."""
    w = World()
    add(w, quad(12.0 * scale, plane="xz"), grey())
    s = scale
    # walls: four slabs, and the lid as four slabs around the hole
    for x, z, sx, sz in ((-1.0, 0, 0.1, 2.0), (1.0, 0, 0.1, 2.0), (0, -1.0, 2.0, 0.1), (0, 1.0, 2.0, 0.1)):
        add(w, cube(1.0), grey(0.6), (x * s, 0.5 * s, z * s), (sx * s, 1.0 * s, sz * s))
    hole = 0.25
    for x, z, sx, sz in ((-(1 + hole) / 2, 0, 1 - hole, 2.0), ((1 + hole) / 2, 0, 1 - hole, 2.0),
                         (0, -(1 + hole) / 2, 2 * hole, 1 - hole), (0, (1 + hole) / 2, 2 * hole, 1 - hole)):
        add(w, cube(1.0), grey(0.6), (x * s, 1.05 * s, z * s), (sx * s, 0.1 * s, sz * s))
    pos = np.array([0.3, 2.6, 0.2]) * s
    d = _unit(np.array([0.0, 0.0, 0.0]) - pos / s)
    from ..render.api.setup_file import rotation_towards

    w.create_entity(Transform(translation=pos, rotation=rotation_towards(d)),
                    SpotLight(intensity=cd * s * s, outer_cone_angle=0.7, inner_cone_angle=0.5, shadow=True))
    # Inside the box, looking down at its floor: dark but for the hole's lit image.
    cam = _camera((-0.75, 0.9, -0.75), (0.25, 0.0, 0.2), scale, yfov=75.0)
    return ShadowCase("spot through a box with a hole", w, cam, Light("spot", tuple(d), tuple(pos), 0.7))


def point_room(scale=1.0, cd=8.0, light=(0.3, 1.4, -0.2)) -> ShadowCase:
    """A 4 x 3 x 4 m closed room (double-sided walls), a box and a sphere, a point light inside."""
    w = World()
    s = scale
    room = cube(1.0)
    add(w, room, grey(0.7, double_sided=True), (0, 1.5 * s, 0), (4 * s, 3 * s, 4 * s))
    add(w, cube(1.0), grey(0.5), (0.9 * s, 0.4 * s, 0.6 * s), (0.8 * s, 0.8 * s, 0.8 * s))
    add(w, uv_sphere(0.35 * s, 48, 96), grey(0.5), (-0.8 * s, 2.0 * s, -0.6 * s))
    add(w, cube(1.0), grey(0.5), (-0.4 * s, 1.3 * s, 1.0 * s), (0.2 * s, 2.6 * s, 0.2 * s))  # a pillar
    pos = np.asarray(light, np.float64) * s
    w.create_entity(Transform(translation=pos), PointLight(intensity=cd * s * s, shadow=True))
    cam = _camera((1.8, 2.7, 1.8), (-0.6, 0.6, -0.8), scale, yfov=75.0)
    return ShadowCase("point light in a room", w, cam, Light("point", position=tuple(pos)))


def helmet_floor(sun=(0.4, -1.0, -0.3), lux=3.0) -> ShadowCase:
    w = World()
    with quiet():
        helmet = load_model(asset_path("DamagedHelmet.glb"))
    w.create_entity(Transform(translation=np.array([0.0, 1.0, 0.0])), ModelInstance(helmet))
    add(w, quad(10.0, plane="xz"), grey(0.5))
    w.create_entity(DirectionalLight(intensity=lux, direction=tuple(_unit(sun))))
    cam = _camera((1.8, 2.2, 3.2), (0.0, 0.6, 0.0), 1.0)
    return ShadowCase("DamagedHelmet on a floor", w, cam, Light("sun", tuple(_unit(sun))))


def casters_grid(count=10_000, sun=(0.35, -1.0, 0.25), lux=3.0) -> ShadowCase:
    """``count`` 6 cm cubes (one mesh: one instanced batch) 0.3 m above a plane, 12 cm apart on a square grid."""
    w = World()
    add(w, quad(16.0, plane="xz"), grey())
    model = model_from_primitives([cube(0.06)], [grey(0.6)])
    model.meshes[0].primitives[0].material = 0
    side = int(np.ceil(np.sqrt(count)))
    spacing = 0.12
    for k in range(count):
        i, j = k % side, k // side
        w.create_entity(Transform(translation=np.array([(i - side / 2) * spacing, 0.3, (j - side / 2) * spacing])),
                        ModelInstance(model))
    w.create_entity(DirectionalLight(intensity=lux, direction=tuple(_unit(sun))))
    cam = _camera((0.0, 2.5, 4.0), (0.0, 0.0, 0.5), 1.0, yfov=50.0)
    return ShadowCase(f"{count} casters", w, cam, Light("sun", tuple(_unit(sun))))
