"""Animations read from files and played through Animator: an InterpolationTest-like file written from the
spec (every sampler mode on translation / rotation / scale, rotations as normalized int16), and the
Khronos CesiumMilkTruck's wheels (shared assets; a full turn, so its keys cross the quaternion sign)."""

import warnings

import numpy as np

from benzin.scene import ModelInstance, Transform, World, load_model
from benzin.scene.animation import Animator
from benzin.scene.pose import Pose
from gltf_rigs import add_animation, axis_quat


def load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(path)


def posed(model, t, animation=None):
    world = World()
    e = world.create_entity(Transform(), ModelInstance(model))
    Animator(world, e, animation).set_time(t)
    return world.component_for_entity(e, Pose)


def same_rotation(a, b, atol):
    return min(np.abs(a - b).max(), np.abs(a + b).max()) <= atol


def test_interpolation_modes_from_a_file(builder, tmp_path):
    builder.triangle_mesh(indices=[0, 1, 2])
    for _ in range(4):
        builder.node(mesh=0)
    times = [0.0, 1.0, 3.0]
    step = [[0, 0, 0], [1, 2, 3], [-1, 0, 5]]
    cubic_scale = np.array([[[0, 0, 0], [1, 1, 1], [1, 0, 0]], [[2, 2, 2], [3, 2, 1], [0, 0, 0]],
                            [[0, 0, 0], [2, 2, 2], [0, 0, 0]]], np.float32).reshape(-1, 3)
    rot = axis_quat((0, 0, 1), [0.0, 2.0, 2.5])
    add_animation(builder, [(0, "translation", times, step, "STEP"), (1, "rotation", times, rot, "LINEAR"),
                            (2, "scale", times, cubic_scale, "CUBICSPLINE")], name="modes")
    # rotations as normalized int16 (allowed for rotation outputs): round(q * 32767)
    q16 = np.round(axis_quat((1, 0, 0), [0.0, 1.0]) * 32767).astype(np.int16)
    anim = builder.json["animations"][0]
    anim["samplers"].append({"input": builder.accessor(np.float32([0, 2])),
                             "output": builder.accessor(q16, normalized=True), "interpolation": "LINEAR"})
    anim["channels"].append({"sampler": 3, "target": {"node": 3, "path": "rotation"}})
    model = load(builder.write(tmp_path / "modes.gltf"))
    assert [(a.name, a.duration) for a in model.animations] == [("modes", 3.0)]
    for t in (-1.0, 0.0, 0.5, 1.0, 2.0, 2.999, 3.0, 9.0):
        pose = posed(model, t)
        k = 0 if t < 1 else 1 if t < 3 else 2
        assert np.array_equal(pose.translation[0], np.float32(step[k]))  # STEP
        angle = np.interp(t, times, [0.0, 2.0, 2.5])
        assert same_rotation(pose.rotation[1], axis_quat((0, 0, 1), angle), 1e-6)  # slerp about one axis
        # Hermite on [1, 3] (t_d = 2) with v1 = (3,2,1), b1 = (0,0,0), v2 = (2,2,2), a2 = (0,0,0)
        if 1 <= t <= 3:
            s = (t - 1) / 2
            h = lambda a, b: (2 * s**3 - 3 * s**2 + 1) * a + (-2 * s**3 + 3 * s**2) * b
            assert np.allclose(pose.scale[2], h(np.array([3, 2, 1.0]), np.array([2, 2, 2.0])), atol=1e-6)
        angle_x = np.clip(t, 0, 2) / 2
        assert same_rotation(pose.rotation[3], axis_quat((1, 0, 0), angle_x), 1e-4)  # int16 keys: ~3e-5


def test_cesium_milk_truck_wheels(sample):
    model = load(sample("CesiumMilkTruck"))
    (anim,) = model.animations
    assert anim.name == "Wheels" and np.isclose(anim.duration, 1.25)
    ch = anim.channels[0]
    keys = anim.samplers[ch.sampler]
    node = model.nodes[ch.node]
    axis = keys.values[1, :3] / np.linalg.norm(keys.values[1, :3])
    angles = np.unwrap(2 * np.arctan2(keys.values[:, :3] @ axis, keys.values[:, 3]))
    assert angles[-1] - angles[0] > 6.0  # about a full turn: the keys cross the quaternion sign
    for k in (0, 7, 30):
        assert same_rotation(posed(model, keys.times[k]).rotation[ch.node], keys.values[k], 1e-12)
    for k in (3, 15, 29):  # midway between keys: the mean angle about the wheel's axis (shortest arc)
        t = 0.5 * (keys.times[k] + keys.times[k + 1])
        q = posed(model, t).rotation[ch.node]
        assert same_rotation(q, axis_quat(axis, 0.5 * (angles[k] + angles[k + 1])), 1e-6)
    pose = posed(model, 0.4)
    parent = pose.node_world[node.parent]
    from benzin.scene.mathutil import compose_trs

    local = compose_trs(pose.translation[ch.node], pose.rotation[ch.node], pose.scale[ch.node])
    assert np.allclose(pose.node_world[ch.node], parent @ local, atol=1e-12)


def test_matrix_nodes(builder, tmp_path):
    """A sheared ``matrix`` node that is not animated keeps its matrix; an animated ``matrix`` node (the spec
    forbids it, exporters write it) starts from its decomposed TRS: the animated path replaces one part."""
    from benzin.scene.mathutil import compose_trs

    builder.triangle_mesh(indices=[0, 1, 2])
    shear = np.eye(4)
    shear[0, 1] = 0.5
    trs = compose_trs([1.0, 2.0, 3.0], axis_quat((0, 1, 0), 0.7), [2.0, 2.0, 2.0])
    builder.node(mesh=0, matrix=shear.T.reshape(-1).tolist())
    builder.node(mesh=0, matrix=trs.T.reshape(-1).tolist())
    add_animation(builder, [(1, "rotation", [0.0, 1.0], axis_quat((0, 0, 1), [0.0, 1.0]), "LINEAR")])
    model = load(builder.write(tmp_path / "matrix.gltf"))
    pose = posed(model, 1.0)
    assert np.allclose(pose.node_world[0], shear, atol=1e-15)
    expect = compose_trs([1.0, 2.0, 3.0], axis_quat((0, 0, 1), 1.0), [2.0, 2.0, 2.0])
    assert np.allclose(pose.node_world[1], expect, atol=1e-6)
