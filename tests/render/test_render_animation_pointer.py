"""KHR_animation_pointer material values reach the screen: a quad whose baseColorFactor and emissiveFactor
are animated renders, at t = 0.5, the same image (+-1/255) as the static quad with those factors set to
the interpolated values; two entities at different times get their own material rows. Their one batch then has
two material rows and reads them per draw, while the still quads' batches read theirs through the material window
(passes/batch_material.py): the comparison holds each path against the other, in the forward and G-buffer passes."""

import warnings

import numpy as np
import pytest

from benzin.scene import ModelInstance, OrthographicCamera, Transform, World, load_model
from benzin.scene.animation import Animator

pytestmark = pytest.mark.gpu
QUAD = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
RED, BLUE = [0.9, 0.1, 0.1, 1.0], [0.1, 0.2, 0.9, 1.0]


def quad_file(b, path, rigs, animated=True, base=RED, emissive=(0.0, 0.0, 0.0), alpha_mode="OPAQUE"):
    b.triangle_mesh(positions=QUAD, indices=[0, 1, 2, 0, 2, 3], NORMAL=np.tile(np.float32([0, 0, 1]), (4, 1)),
                    material=0)
    b.add("materials", {"pbrMetallicRoughness": {"baseColorFactor": list(base), "metallicFactor": 0.0,
                                                 "roughnessFactor": 0.6},
                        "emissiveFactor": list(emissive), "alphaMode": alpha_mode})
    b.node(mesh=0)
    if animated:
        rigs.add_animation(b, [
            ("/materials/0/pbrMetallicRoughness/baseColorFactor", "pointer", [0.0, 1.0], [RED, BLUE], "LINEAR"),
            ("/materials/0/emissiveFactor", "pointer", [0.0, 1.0], [[0, 0, 0], [0.0, 0.4, 0.2]], "LINEAR"),
        ], name="tint")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(b.write(path))


def camera():
    cam = OrthographicCamera(2.4, 1.2, 0.05, 20.0)
    cam.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0))
    return cam


def shoot(world, ref, r=None, geometry="auto"):
    r = r or ref.renderer((24, 24), keep_gbuffer=False, ambient=0.3, background=(0.0, 0.0, 0.0), geometry=geometry)
    return r.render(world, camera()).read()[..., :3].astype(int), r


def window_rows(r) -> list:
    """Per batch, the material row its passes read through the window (None: per draw)."""
    return [b.material_row for b in r.scene.batches]


@pytest.mark.parametrize("geometry, alpha_mode", [("forward", "OPAQUE"), ("raster", "OPAQUE"), ("auto", "BLEND")])
def test_material_pointer_values_are_drawn(ref, rigs, builder, tmp_path, geometry, alpha_mode):
    """(BLEND, alpha 1: the same colours drawn by the transparent pass.)"""
    model = quad_file(builder, tmp_path / "anim.gltf", rigs, alpha_mode=alpha_mode)
    world = World()
    left = world.create_entity(Transform(translation=np.array([-1.1, 0.0, 0.0]), scale=np.full(3, 0.5)),
                               ModelInstance(model))
    right = world.create_entity(Transform(translation=np.array([1.1, 0.0, 0.0]), scale=np.full(3, 0.5)),
                                ModelInstance(model))
    Animator(world, left).set_time(0.5)
    Animator(world, right).set_time(0.0)
    got, r = shoot(world, ref, geometry=geometry)
    assert window_rows(r) == [None]  # one batch, two poses' rows: read per draw
    assert [b.blend for b in r.scene.batches] == [alpha_mode == "BLEND"]

    half = [(a + b) / 2 for a, b in zip(RED, BLUE)]
    still_half = quad_file(type(builder)(), tmp_path / "half.gltf", rigs, animated=False, base=half,
                           emissive=(0.0, 0.2, 0.1), alpha_mode=alpha_mode)
    still_red = quad_file(type(builder)(), tmp_path / "red.gltf", rigs, animated=False, base=RED, alpha_mode=alpha_mode)
    expect_world = World()
    expect_world.create_entity(Transform(translation=np.array([-1.1, 0.0, 0.0]), scale=np.full(3, 0.5)),
                               ModelInstance(still_half))
    expect_world.create_entity(Transform(translation=np.array([1.1, 0.0, 0.0]), scale=np.full(3, 0.5)),
                               ModelInstance(still_red))
    expected, r_still = shoot(expect_world, ref, geometry=geometry)
    assert len(window_rows(r_still)) == 2 and None not in window_rows(r_still)  # through the window
    assert (expected.sum(-1) > 0).sum() > 60
    assert np.abs(got - expected).max() <= 1
    assert np.abs(expected[:, :12] - expected[:, 12:][:, ::-1]).max() > 20  # the two halves differ

    Animator(world, right).set_time(1.0)  # one pose moved: only its rows are rewritten
    later, _ = shoot(world, ref, r)
    assert np.abs(later[:, :12] - got[:, :12]).max() <= 1 and np.abs(later[:, 12:] - got[:, 12:]).max() > 20


@pytest.mark.parametrize("geometry", ["forward", "raster"])
def test_one_posed_entity_reads_its_rows_through_the_window(ref, rigs, builder, tmp_path, geometry):
    """One animated entity: its batch has one material row (its pose's), read through the window; a moved pose
    rewrites that row's window too (MaterialTable.update_poses), so each time draws its own interpolated values."""
    model = quad_file(builder, tmp_path / "anim.gltf", rigs)
    world = World()
    e = world.create_entity(Transform(), ModelInstance(model))
    Animator(world, e).set_time(0.5)
    got, r = shoot(world, ref, geometry=geometry)
    assert len(window_rows(r)) == 1 and window_rows(r)[0] is not None
    Animator(world, e).set_time(1.0)
    later, _ = shoot(world, ref, r)
    for t, image in ((0.5, got), (1.0, later)):
        base = [a + t * (b - a) for a, b in zip(RED, BLUE)]
        still = quad_file(type(builder)(), tmp_path / f"still{t}.gltf", rigs, animated=False, base=base,
                          emissive=(0.0, 0.4 * t, 0.2 * t))
        expect_world = World()
        expect_world.create_entity(Transform(), ModelInstance(still))
        expected, _ = shoot(expect_world, ref, geometry=geometry)
        assert (expected.sum(-1) > 0).sum() > 60
        assert np.abs(image - expected).max() <= 1, t
    assert np.abs(later - got).max() > 20


def test_file_light_follows_its_node_and_pointers(ref, rigs, builder, tmp_path):
    """A point light on an animated node, its intensity animated by a pointer: at t = 0.5 the frame equals the
    quad lit by a PointLight placed at the interpolated position with the interpolated intensity."""
    from benzin.render.api.render import world_from_file
    from benzin.scene import PointLight

    builder.triangle_mesh(positions=QUAD, indices=[0, 1, 2, 0, 2, 3],
                          NORMAL=np.tile(np.float32([0, 0, 1]), (4, 1)), material=0)
    builder.add("materials", {"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0,
                                                       "roughnessFactor": 0.7}})
    builder.json["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 2.0}]}}
    builder.json["extensionsUsed"] = ["KHR_lights_punctual", "KHR_animation_pointer"]
    builder.node(mesh=0)
    builder.node(translation=[-0.5, 0.0, 0.6], extensions={"KHR_lights_punctual": {"light": 0}})
    rigs.add_animation(builder, [
        (1, "translation", [0.0, 1.0], [[-0.5, 0.0, 0.6], [0.5, 0.2, 0.6]], "LINEAR"),
        ("/extensions/KHR_lights_punctual/lights/0/intensity", "pointer", [0.0, 1.0], [[2.0], [6.0]], "LINEAR"),
    ])
    world, model = world_from_file(builder.write(tmp_path / "light.gltf"))
    owner = next(e for e, _ in world.get_component(ModelInstance))
    rest, r = shoot(world, ref)
    Animator(world, owner).set_time(0.5)
    got, _ = shoot(world, ref, r)

    static = World()
    static.create_entity(Transform(), ModelInstance(model))
    static.create_entity(Transform(translation=np.array([0.0, 0.1, 0.6])), PointLight(intensity=4.0))
    expected, _ = shoot(static, ref)
    assert (expected.sum(-1) > 30).sum() > 60
    assert np.abs(got - expected).max() <= 1
    assert np.abs(got - rest).max() > 20
