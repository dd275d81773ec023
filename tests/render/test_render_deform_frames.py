"""The deformation pass in frames: a skinned + morphed model renders like the same mesh deformed on the
CPU (float64 reference) and drawn static (+-1/255, every geometry path); only poses that moved are
re-deformed; static scenes have no pass, buffer or permutation; describe() shows the pass."""

import numpy as np
import pytest

from benzin.render.settings import Sun
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.animation import Animator
from benzin.scene.animation_data import MorphTargets
from benzin.scene.model import Material, Mesh, MeshInstance, Model, Node, Primitive
from benzin.scene.primitives import cube
from benzin.scene.procedural_rig import skinned_tube
from benzin.scene.skinning_reference import deform_instance

pytestmark = pytest.mark.gpu
ENTITY = Transform(translation=np.array([0.2, -0.9, 0.1]),
                   rotation=np.array([0.0, np.sin(0.3), 0.0, np.cos(0.3)]), scale=np.array([1.1, 1.1, 1.1]))


def tube():
    m = skinned_tube(vertices=1200, joints=10, radius=0.3, morph_targets=3)
    m.materials[0] = Material(base_color_factor=(0.7, 0.45, 0.25, 1.0), metallic_factor=0.0, roughness_factor=0.45)
    return m


def shoot(world, r):
    cam = OrthographicCamera(1.6, 1.6, 0.05, 20.0)
    cam.look_at((1.5, 1.2, 4.0), (0.0, 0.0, 0.0))
    return r.render(world, cam).read()[..., :3].astype(int)


def renderer(ref, geometry):
    # No shadows: their cascades are fitted to the draws' bounds, which differ (posed box against the
    # baked mesh's exact box) while the geometry is the same; this compares the deformation.
    return ref.renderer((48, 48), keep_gbuffer=False, geometry=geometry, ambient=0.05, background=(0.0, 0.0, 0.0),
                        sun=Sun(direction=(-0.3, -1.0, -0.5), intensity=2.5), shadows="none")


def baked(model, pose):
    """The model's one primitive deformed on the CPU (float64 reference, model space), as a static Model."""
    (d,) = deform_instance(pose, model.instances[0])
    src = model.meshes[0].primitives[0]
    prim = Primitive(positions=d.positions.astype(np.float32), indices=src.indices,
                     normals=d.normals.astype(np.float32), tangents=d.tangents.astype(np.float32), material=0)
    return Model(path="<baked>", meshes=[Mesh("baked", [prim])], materials=model.materials,
                 instances=[MeshInstance(0, np.eye(4))])


@pytest.mark.parametrize("geometry", ["raster", "visibility", "compute"])
def test_deformed_model_renders_like_the_cpu_deformed_mesh(ref, geometry):
    model = tube()
    world = World()
    e = world.create_entity(Transform(ENTITY.translation, ENTITY.rotation, ENTITY.scale), ModelInstance(model))
    r = renderer(ref, geometry)
    rest = shoot(world, r)
    pose = Animator(world, e).set_time(0.3).pose
    got = shoot(world, r)

    expect_world = World()
    expect_world.create_entity(Transform(ENTITY.translation, ENTITY.rotation, ENTITY.scale),
                               ModelInstance(baked(model, pose)))
    expected = shoot(expect_world, renderer(ref, geometry))
    lit = (expected.sum(-1) > 0).sum()
    assert lit > 200, lit
    assert np.abs(got - expected).max() <= 1
    assert np.abs(got - rest).max() > 40  # the pose moved the mesh: the comparison can fail


def test_only_moved_poses_are_deformed_again(ref):
    model = skinned_tube(vertices=320, joints=6, morph_targets=1)
    n = model.meshes[0].primitives[0].vertex_count
    world = World()
    a, b = (world.create_entity(Transform(translation=np.array([x, 0.0, 0.0])), ModelInstance(model))
            for x in (0.0, 1.0))
    anim_a, anim_b = Animator(world, a).set_time(0.1), Animator(world, b).set_time(0.2)
    r = renderer(ref, "raster")
    shoot(world, r)
    d = r.scene.deformer
    assert d.threads == 2 * n and d.frames_deformed == 1
    shoot(world, r)
    assert d.threads == 0 and d.frames_deformed == 1  # nothing moved: no dispatch, no upload
    before = r.scene.draw_buffer
    anim_b.set_time(0.6)
    shoot(world, r)
    assert d.threads == n and d.frames_deformed == 2 and r.scene.draw_buffer is before
    anim_a.set_time(0.5)
    anim_b.set_time(0.7)
    shoot(world, r)
    assert d.threads == 2 * n


def test_static_scenes_have_no_deformation(ref):
    """No pass, no buffer, no permutation for a cube, nor for a morphed mesh without a Pose whose default
    weights are all 0; the same mesh with a non-zero default weight is deformed (the test can fail)."""
    prim = cube(0.5)
    prim.material = 0
    morphed = Primitive(positions=prim.positions, indices=prim.indices, normals=prim.normals, material=0,
                        morph=MorphTargets(positions=np.ones((2, prim.vertex_count, 3), np.float32)))
    eye = np.eye(4)
    for p, weights, expect in ((prim, None, False), (morphed, [0.0, 0.0], False), (morphed, [0.5, 0.0], True)):
        mesh = Mesh("m", [p], morph_weights=None if weights is None else np.array(weights))
        model = Model(path="<static>", meshes=[mesh], materials=[Material()], nodes=[Node("n", -1, eye, eye, mesh=0)],
                      instances=[MeshInstance(0, eye, node=0)])
        world = World()
        world.create_entity(Transform(), ModelInstance(model))
        r = renderer(ref, "raster")
        shoot(world, r)
        d = r.scene.deformer
        assert d.active == expect and (d.nbytes > 0) == expect and r.features.deform == expect
        assert ("deform" in r.plan.live_passes) == expect and ("deform.wgsl" in r.describe()) == expect
        assert (r.scene.geometry.deformed_count > 0) == expect


def test_describe_shows_the_pass_and_its_buffers(ref):
    world = World()
    e = world.create_entity(Transform(), ModelInstance(skinned_tube(vertices=160, joints=4)))
    Animator(world, e).set_time(0.2)
    r = renderer(ref, "raster")
    shoot(world, r)
    text = r.describe()
    assert r.plan.live_passes[0] == "deform" and "deform.wgsl" in text
    for name in ("deform.jobs", "deform.pose", "deform.influences", "scene.vertices"):
        assert name in text
    # the entity removed: the pass and its buffers go with it
    world.delete_entity(e, immediate=True)
    shoot(world, r)
    assert "deform" not in r.plan.live_passes and not r.scene.deformer.active
