"""GPU skinning and morphing (passes/deform.py) read back from the geometry pool against the float64
reference (benzin.scene.skinning_reference): positions within 1e-5 of the coordinates' magnitude,
unit normals and tangents within 1e-5. Skins, morphs, both, 8 influences, flat normals, a character
1e4 m from the origin, and the stiff cases: 1,000 joints, 100 morph targets, weights summing to 0."""

import warnings

import numpy as np
import pytest

from benzin.render.gpu_structs import VERTEX
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World, load_model
from benzin.scene import animation
from benzin.scene.animation import Animator
from benzin.scene.procedural_rig import skinned_tube
from benzin.scene.skinning_reference import deform, deform_instance

pytestmark = pytest.mark.gpu


def load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(path)


def posed_world(model, times=(0.3,), transform=None):
    world = World()
    for i, t in enumerate(times):
        e = world.create_entity(transform or Transform(translation=np.array([i * 0.5, 0.0, 0.0])),
                                ModelInstance(model))
        Animator(world, e).set_time(t)
    return world


def draw(world, ref, r=None):
    r = r or ref.renderer((8, 8), keep_gbuffer=False)
    cam = OrthographicCamera(3.0, 3.0, 0.05, 50.0)
    cam.look_at((0.0, 1.0, 8.0), (0.0, 1.0, 0.0))
    r.render(world, cam)
    return r


def copies(r):
    """[(DeformTarget, positions (N, 3), normals (N, 3), tangents (N, 4))] read back from the pool."""
    v = r.scene.geometry.vertices.read(VERTEX.dtype)
    out = []
    for t, first in r.scene.deformer.copies:
        g = v[first: first + t.prim.vertex_count]
        out.append((t, np.stack([g["px"], g["py"], g["pz"]], 1).astype(np.float64),
                    np.stack([g["nx"], g["ny"], g["nz"]], 1).astype(np.float64),
                    np.stack([g["tx"], g["ty"], g["tz"], g["tw"]], 1).astype(np.float64)))
    return out


def reference(t, prim=None):
    prim = prim or t.prim
    w = t.pose.morph_weights(t.node) if t.targets else None
    if t.skin < 0:
        return deform(prim, w)
    return deform(prim, w, t.pose.skin_palette(t.skin), t.pose.skin_normal_palette(t.skin))


def assert_matches_reference(r, prim_for=None, expect=None) -> dict:
    """Every deformed copy against the reference; returns the worst errors (and checks their count).
    The attributes deformation leaves alone (uvs, colours, tangent sign) are the rest vertex's, bit for bit."""
    got = copies(r)
    v = r.scene.geometry.vertices.read(VERTEX.dtype)
    for t, first in r.scene.deformer.copies:
        n = t.prim.vertex_count
        for f in ("u0", "v0", "u1", "v1", "tw", "color_rg", "color_ba"):
            assert np.array_equal(v[f][first: first + n], v[f][t.src: t.src + n]), f
    assert got and (expect is None or len(got) == expect), len(got)
    worst = {"positions": 0.0, "normals": 0.0, "tangents": 0.0}
    for t, p, n, tan in got:
        ref = reference(t, prim_for(t.prim) if prim_for else None)
        e = np.abs(p - ref.positions).max() / np.abs(ref.positions).max()
        worst["positions"] = max(worst["positions"], e)
        if ref.normals is not None:
            worst["normals"] = max(worst["normals"], np.abs(n - ref.normals).max())
        if ref.tangents is not None:
            worst["tangents"] = max(worst["tangents"], np.abs(tan - ref.tangents).max())
    assert worst["positions"] < 1e-5 and worst["normals"] < 1e-5 and worst["tangents"] < 1e-5, worst
    return worst


def test_skin_with_normals_and_tangents(ref, rigs, builder, tmp_path):
    model = load(rigs.simple_skin(builder, axis=(0, 1, 0)).write(tmp_path / "skin.gltf"))
    r = draw(posed_world(model, (0.6,)), ref)
    assert_matches_reference(r, expect=1)
    (t, p, _, _), = copies(r)
    (truth,) = deform_instance(t.pose, model.instances[0])  # model space = anchor + what the pool holds
    assert np.abs(p + t.pose.anchors[0] - truth.positions).max() < 1e-6


def test_morph_only_with_normal_deltas(ref, rigs, builder, tmp_path):
    deltas = [[[0, 0, 0.5], [0, 0, 0], [0, 0, 0], [0, 0, 0]], [[0, 0, 0], [0.3, 0.2, 0], [0, 0, 0], [0, 0, 0]]]
    ndeltas = [[[0.5, 0, 0]] * 4, [[0, 0.5, 0]] * 4]
    model = load(rigs.morph_square(builder, deltas, mesh_weights=[0.7, 0.4], normal_deltas=ndeltas)
                 .write(tmp_path / "morph.gltf"))
    world = World()
    world.create_entity(Transform(), ModelInstance(model))  # no Pose: the rest pose with the mesh's weights
    r = draw(world, ref)
    assert_matches_reference(r, expect=1)
    (_, p, _, _), = copies(r)
    assert np.allclose(p[0], [0, 0, 0.35], atol=1e-6) and np.allclose(p[1], [1.12, 0.08, 0], atol=1e-6)


def test_skin_and_morph_many_instances_playing(ref):
    """Five instances of a skinned + morphed tube at their own speeds: one PoseArrays block, one job each."""
    model = skinned_tube(vertices=640, joints=8, morph_targets=3)
    world = posed_world(model, times=(0.0, 0.1, 0.2, 0.3, 0.4))
    for i, (e, _) in enumerate(world.get_component(ModelInstance)):
        Animator(world, e).play(speed=0.5 + 0.3 * i)
    r = draw(world, ref)
    for _ in range(3):
        animation.update(world, 0.07)  # the first update moves the poses into one block: a re-layout
        draw(world, ref, r)
        assert_matches_reference(r, expect=5)
        lo, hi = r.scene.draw_bounds()  # the posed boxes (culling, sorting) hold every deformed vertex
        for t, p, _, _ in copies(r):
            d = next(first for tt, first, _ in r.scene._copy_draws if tt is t)
            assert np.all(p >= lo[d]) and np.all(p <= hi[d])
            assert np.all(hi[d] - lo[d] <= (p.max(0) - p.min(0)) * 1.5 + 0.05)  # and not absurdly large
    assert r.scene.deformer.threads == 5 * model.meshes[0].primitives[0].vertex_count


def eight_influences(model, seed=3):
    """Replace the tube's 2 influences by 8 around each vertex's height, random convex weights."""
    prim = model.meshes[0].primitives[0]
    joints = len(model.skins[0].joints)
    rng = np.random.default_rng(seed)
    base = np.floor(prim.positions[:, 1] / prim.positions[:, 1].max() * (joints - 1)).astype(int)
    j = np.clip(base[:, None] + np.arange(-3, 5)[None, :], 0, joints - 1)
    w = rng.dirichlet(np.ones(8), size=len(j))
    prim.joints, prim.joint_weights = j.astype(np.uint16), (w / w.sum(1, keepdims=True)).astype(np.float32)
    return model


def test_eight_influences_and_scaled_joints(ref):
    """8 influences; joints scaled non-uniformly (each its own determinant), so normals need each joint's
    inverse-transpose blended by weight (a blend of the joint matrices themselves would be off)."""
    model = eight_influences(skinned_tube(vertices=800, joints=12, morph_targets=2))
    world = posed_world(model, (0.35,))
    pose = Animator(world, next(iter(world.get_component(ModelInstance)))[0]).pose
    pose.scale[2:12:3] = [[1.6, 0.7, 1.0], [0.5, 1.0, 2.0], [1.0, 1.3, 0.6], [2.0, 2.0, 0.5]][: len(pose.scale[2:12:3])]
    pose.update()
    r = draw(world, ref)
    assert_matches_reference(r, expect=1)
    assert r.scene.deformer.copies[0][0].prim.joints.shape[1] == 8


def test_flat_normals_follow_the_deformed_triangles(ref, rigs, builder, tmp_path):
    model = load(rigs.simple_skin(builder, axis=(0, 1, 0), normals=False).write(tmp_path / "flat.gltf"))
    assert model.meshes[0].primitives[0].flat_normals
    r = draw(posed_world(model, (1.0,)), ref)
    assert_matches_reference(r, expect=1)
    (_, _, n, _), = copies(r)
    assert np.allclose(n[-3:], [1, 0, 0], atol=1e-5)  # the top quad turned to +X with joint 1


def test_character_1e4_m_from_the_origin(ref, rigs, builder, tmp_path):
    """The anchor scheme (docs/animation.md): the pool holds anchor-space vertices, exact to float32 of the
    character's size; the draw matrix is entity world @ anchor."""
    offset = np.array([1e4, -3e3, 1e4])
    rigs.simple_skin(builder, axis=(1, 1, 0))
    builder.json["scenes"][0]["nodes"] = [0, 3]
    builder.node(root=False, translation=list(map(float, offset)), children=[1])
    model = load(builder.write(tmp_path / "far.gltf"))
    r = draw(posed_world(model, (0.7,), Transform()), ref)
    worst = assert_matches_reference(r, expect=1)
    (t, p, _, _), = copies(r)
    (truth,) = deform_instance(t.pose, model.instances[0])
    size = 2.0
    assert np.abs(p + t.pose.anchors[0] - truth.positions).max() / size < 1e-6, worst
    local = r.scene._local_now[0]
    assert np.allclose(local[:3, 3], offset) and np.allclose(local[:3, :3], np.eye(3))


def test_thousand_joints(ref):
    model = skinned_tube(vertices=4000, joints=1000, segments=8)
    r = draw(posed_world(model, (0.3,)), ref)
    assert_matches_reference(r, expect=1)


def test_hundred_morph_targets(ref):
    model = skinned_tube(vertices=480, joints=4, morph_targets=100)
    r = draw(posed_world(model, (0.45,)), ref)
    (t, _, _, _), = copies(r)
    assert t.targets == 100 and np.count_nonzero(t.pose.morph_weights(t.node)) > 90
    assert_matches_reference(r, expect=1)


def test_weights_summing_to_zero_follow_the_first_joint(ref, rigs, builder, tmp_path):
    """From a file (the importer's fallback) and from a hand-made primitive (the pass applies the same)."""
    w = np.zeros((10, 4), np.float32)
    w[:8, 0] = 1.0
    j = np.tile(np.uint8([1, 0, 0, 0]), (10, 1))
    j[:8] = 0
    model = load(rigs.simple_skin(builder, weights=w, joints=j).write(tmp_path / "z.gltf"))
    r = draw(posed_world(model, (1.0,)), ref)
    assert_matches_reference(r)
    (_, p, _, _), = copies(r)
    assert np.allclose(p[9], [-1, 2, 0], atol=1e-5)  # carried rigidly by joint 1 (JOINTS_0.x)

    tube = skinned_tube(vertices=320, joints=6)
    prim = tube.meshes[0].primitives[0]
    fixed = type(prim)(**{**prim.__dict__, "joint_weights": prim.joint_weights.copy()})
    prim.joint_weights[::7] = 0.0  # hand-made rows summing to 0
    fixed.joint_weights[::7] = [1, 0, 0, 0]
    r = draw(posed_world(tube, (0.5,)), ref)
    assert_matches_reference(r, prim_for=lambda _: fixed)
