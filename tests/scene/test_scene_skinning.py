"""Joint palettes and the float64 skinning/morph reference against hand-computed cases and stiff ones:
the tutorial's Simple Skin bent 90 degrees, normals and tangents, morph-then-skin order, flat normals,
a character 1e4 m from the origin (float32 in anchor space vs float64), a 1,000-joint chain, bounds."""

import warnings

import numpy as np
import pytest

from benzin.scene import ModelInstance, Transform, World, load_model
from benzin.scene.animation import Animator
from benzin.scene.animation_data import MorphTargets, Skin
from benzin.scene.model import Mesh, MeshInstance, Model, Node, Primitive
from benzin.scene.pose import Pose
from benzin.scene.pose_bounds import posed_bounds
from benzin.scene.procedural_rig import skinned_tube
from benzin.scene.skinning_reference import deform, deform_instance
from gltf_rigs import STRIP, simple_skin


def posed(model, t):
    world = World()
    e = world.create_entity(Transform(), ModelInstance(model))
    Animator(world, e).set_time(t)
    return world.component_for_entity(e, Pose)


def load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(path)


def test_simple_skin_bent_90_degrees_by_hand(builder, tmp_path):
    """Joint 1 turns 90 degrees about +Z around (0, 1, 0); v' = (1 - w) v + w (R (v - c) + c)."""
    model = load(simple_skin(builder).write(tmp_path / "skin.gltf"))
    pose = posed(model, 1.0)
    (d,) = deform_instance(pose, model.instances[0])
    expect = {0: (0, 0, 0), 1: (1, 0, 0), 5: (0.5, 1.5, 0), 7: (-0.125, 1.875, 0), 9: (-1, 2, 0), 8: (-1, 1, 0)}
    for v, e in expect.items():
        assert np.allclose(d.positions[v], e, atol=1e-6), (v, d.positions[v])  # float32 key rotations
    assert np.allclose(d.normals, [0, 0, 1], atol=1e-6)  # a rotation about Z keeps the strip's normal
    assert pose.palette.dtype == np.float64 and pose.palette.shape == (2, 4, 4)


def test_normals_and_tangents_by_hand(builder, tmp_path):
    """Rotation about +Y: n = normalize(sum w_i R_i^-T n0), t = normalize(sum w_i R_i t0), w kept."""
    model = load(simple_skin(builder, axis=(0, 1, 0)).write(tmp_path / "skin.gltf"))
    (d,) = deform_instance(posed(model, 1.0), model.instances[0])
    w = 0.75  # vertex 7: (1, 1.5, 0) with weights (0.25, 0.75)
    assert np.allclose(d.positions[7], [0.25, 1.5, -0.75], atol=1e-6)
    assert np.allclose(d.normals[7], np.array([w, 0, 1 - w]) / np.hypot(w, 1 - w), atol=1e-6)
    assert np.allclose(d.tangents[7], np.r_[np.array([1 - w, 0, -w]) / np.hypot(w, 1 - w), 1.0], atol=1e-6)
    assert np.allclose(d.normals[9], [1, 0, 0], atol=1e-6) and np.allclose(d.tangents[9], [0, 0, -1, 1], atol=1e-6)


def one_vertex_model(position, delta, rotation_z, scale=1.0):
    """One vertex skinned fully to one joint (rotated about Z, scaled), with one morph target."""
    prim = Primitive(positions=np.array([position], np.float32), indices=np.zeros(0, np.uint32),
                     normals=np.array([[0, 0, 1]], np.float32), joints=np.zeros((1, 4), np.uint16),
                     joint_weights=np.array([[1, 0, 0, 0]], np.float32),
                     morph=MorphTargets(positions=np.array([[delta]], np.float32)))
    c, s = np.cos(rotation_z), np.sin(rotation_z)
    joint = np.array([[c * scale, -s * scale, 0, 0], [s * scale, c * scale, 0, 0], [0, 0, scale, 0], [0, 0, 0, 1]])
    eye = np.eye(4)
    nodes = [Node("mesh", -1, eye, eye, mesh=0, skin=0), Node("joint", -1, joint, joint)]
    return Model(path="<1v>", meshes=[Mesh("m", [prim], morph_weights=np.array([1.0]))], nodes=nodes,
                 instances=[MeshInstance(0, eye, 0)], skins=[Skin("s", np.array([1]), np.eye(4)[None], root=1)])


def test_morph_then_skin():
    model = one_vertex_model((1, 0, 0), (0, 1, 0), np.pi / 2)
    world = World()
    e = world.create_entity(Transform(), ModelInstance(model))
    pose = Pose(model)
    world.add_component(e, pose)
    (d,) = deform_instance(pose, model.instances[0])
    assert np.allclose(d.positions[0], [-1, 1, 0], atol=1e-15)  # R (p + dp); skin-then-morph would give (0, 2, 0)


def test_zero_scale_joint_stays_finite():
    model = one_vertex_model((1, 0, 0), (0, 0, 0), 0.3, scale=0.0)
    pose = Pose(model)
    assert np.all(np.isfinite(pose.normal_palette))
    (d,) = deform_instance(pose, model.instances[0])
    assert np.all(np.isfinite(d.positions)) and np.all(np.isfinite(d.normals))


def test_flat_normals_recomputed_after_deforming(builder, tmp_path):
    model = load(simple_skin(builder, axis=(0, 1, 0), normals=False).write(tmp_path / "flat.gltf"))
    (d,) = deform_instance(posed(model, 1.0), model.instances[0])
    tri = d.positions.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert np.allclose(d.normals.reshape(-1, 3, 3), n[:, None, :], atol=1e-6)
    assert np.allclose(n[-1], [1, 0, 0], atol=1e-6)  # the top quad (weight 1 on joint 1) turned to +X


def far_skin(builder, offset):
    simple_skin(builder, axis=(1, 1, 0))
    builder.json["scenes"][0]["nodes"] = [0, 3]
    builder.node(root=False, translation=list(map(float, offset)), children=[1])
    return builder


def test_character_far_from_origin_keeps_float32_precision(builder, tmp_path):
    """Joints 1e4 m out: float32 skinning in the anchor space the palette is given in stays within 1e-6 of
    the character's size of the float64 truth; a float32 palette in model space would not (~1e-4)."""
    offset = np.array([1e4, -3e3, 1e4])
    model = load(far_skin(builder, offset).write(tmp_path / "far.gltf"))
    pose = posed(model, 0.7)
    prim = model.meshes[0].primitives[0]
    (truth,) = deform_instance(pose, model.instances[0])  # float64, model space
    anchor = pose.anchors[0]
    assert np.allclose(anchor, offset)
    size = 2.0

    def skin32(palette):  # what a float32 GPU pass computes
        m = np.einsum("nk,nkrc->nrc", prim.joint_weights, palette.astype(np.float32)[prim.joints.astype(int)])
        return np.einsum("nrc,nc->nr", m[:, :3, :3], prim.positions) + m[:, :3, 3]

    rel = skin32(pose.palette).astype(np.float64)
    err = np.abs(rel + anchor - truth.positions).max() / size
    assert err < 1e-6, err
    absolute = pose.palette.copy()
    absolute[:, :3, 3] += anchor[None]
    naive = np.abs(skin32(absolute).astype(np.float64) - truth.positions).max() / size
    assert naive > 1e-4, naive  # the cancellation the anchor avoids


def test_thousand_joint_chain_matches_sequential_products():
    model = skinned_tube(vertices=4000, joints=1000, segments=8)
    pose = posed(model, 0.3)
    local = [None] * len(model.nodes)
    world = [None] * len(model.nodes)
    for i, nd in enumerate(model.nodes):  # an independent, unbatched hierarchy walk
        from benzin.scene.mathutil import compose_trs

        local[i] = compose_trs(pose.translation[i], pose.rotation[i], pose.scale[i])
        world[i] = local[i] if nd.parent < 0 else world[nd.parent] @ local[i]
    skin = model.skins[0]
    expect = np.array([world[j] for j in skin.joints]) @ skin.inverse_bind
    expect[:, :3, 3] -= world[skin.root][:3, 3]
    assert np.abs(pose.skin_palette(0) - expect).max() < 1e-12
    (d,) = deform_instance(pose, model.instances[0])
    tip = d.positions[np.argmax(model.meshes[0].primitives[0].positions[:, 1])]
    assert np.all(np.isfinite(d.positions)) and np.linalg.norm(tip - world[skin.joints[-1]][:3, 3]) < 0.2


def test_weights_summing_to_zero_move_with_joint_zero(builder, tmp_path):
    w = np.zeros((10, 4), np.float32)
    w[:8, 0] = 1.0
    j = np.tile(np.uint8([1, 0, 0, 0]), (10, 1))
    j[:8] = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = load_model(simple_skin(builder, weights=w, joints=j).write(tmp_path / "z.gltf"))
    (d,) = deform_instance(posed(model, 1.0), model.instances[0])
    assert np.allclose(d.positions[9], [-1, 2, 0], atol=1e-6)  # (1, 2, 0) carried by joint 1 (JOINTS_0.x)


def test_deform_without_skin_is_the_morph():
    prim = Primitive(positions=np.zeros((2, 3), np.float32), indices=np.zeros(0, np.uint32),
                     morph=MorphTargets(positions=np.array([[[1, 0, 0], [0, 2, 0]], [[0, 0, 3], [1, 1, 1]]],
                                                           np.float32)))
    d = deform(prim, [0.5, 2.0])
    assert np.allclose(d.positions, [[0.5, 0, 6], [2, 3, 2]], atol=0)


@pytest.mark.parametrize("t", [0.0, 0.13, 0.5, 0.77])
def test_posed_bounds_contain_the_deformed_mesh(t):
    model = skinned_tube(vertices=800, joints=10, morph_targets=4)
    pose = posed(model, t)
    (d,) = deform_instance(pose, model.instances[0])
    lo, hi = posed_bounds(pose)
    assert np.all(d.positions >= lo) and np.all(d.positions <= hi)
    extent = d.positions.max(0) - d.positions.min(0)
    assert np.all((hi - lo) <= extent + 0.5 * extent.max())  # conservative, not absurd


def test_skin_strip_positions_unchanged_in_rest_pose(builder, tmp_path):
    model = load(simple_skin(builder).write(tmp_path / "skin.gltf"))
    (d,) = deform_instance(posed(model, 0.0), model.instances[0])
    assert np.allclose(d.positions, STRIP, atol=1e-7)


def test_pose_kernels_equal_the_plain_helpers():
    from benzin.scene.mathutil import compose_trs, normal_matrices
    from benzin.scene.pose_math import compose_into, inverse_transpose3, joint_palette

    rng = np.random.default_rng(5)
    t, q, s = rng.normal(size=(7, 9, 3)), rng.normal(size=(7, 9, 4)), rng.uniform(-2, 2, size=(7, 9, 3))
    q[0, 0] = 0.0  # zero quaternion -> identity in both
    m = compose_into(np.empty((7, 9, 4, 4)), t, q, s)
    assert np.abs(m - compose_trs(t, q, s)).max() < 1e-14
    ibm = compose_trs(rng.normal(size=(5, 3)), rng.normal(size=(5, 4)), rng.uniform(0.5, 2, size=(5, 3)))
    joints = np.array([3, 0, 8, 8, 2])
    assert np.abs(joint_palette(m, joints, ibm) - np.matmul(m[:, joints], ibm)).max() < 1e-13
    assert np.allclose(inverse_transpose3(m), normal_matrices(m), rtol=1e-10, atol=1e-12)
