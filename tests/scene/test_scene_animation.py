"""Keyframe evaluation against closed forms (STEP / LINEAR / slerp / CUBICSPLINE), playback rules, batching.

References are analytic: a cubic polynomial that a Hermite segment with exact tangents must reproduce,
rotation angles of slerp between axis rotations, piecewise-constant / linear functions.
"""

import warnings

import numpy as np
import pytest

import benzin.scene.keyframes as kf
from benzin.errors import ConfigError
from benzin.scene import ModelInstance, Transform, World, load_model
from benzin.scene.animation import AnimationState, Animator, update
from benzin.scene.animation_data import Animation, Channel, KeyframeSampler
from benzin.scene.keyframes import TrackSet
from benzin.scene.model import Model, Node
from benzin.scene.pose import Pose
from benzin.scene.procedural_rig import skinned_tube
from gltf_rigs import add_animation, axis_quat, morph_square

T_OUT = np.array([-1.0, -1e-9, 0.0, 0.25, 0.5, 0.999, 1.0, 1.5, 2.0, 2.5, 3.0, 1e9])


def scalar(times, values, interp):
    shape = (len(times), 3, -1) if interp == "CUBICSPLINE" else (len(times), -1)
    return KeyframeSampler(np.asarray(times, float), np.asarray(values, float).reshape(shape), interp)


def eval_scalar(sampler, t):
    sv, _, _, _ = TrackSet([(sampler, 0, 0)]).evaluate(t)
    return sv[:, 0]


def test_step_and_linear_against_closed_forms():
    times, vals = [0.0, 1.0, 3.0], [2.0, 5.0, -1.0]
    t = T_OUT
    step = eval_scalar(scalar(times, vals, "STEP"), t)
    expect_step = np.where(t < 1, 2.0, np.where(t < 3, 5.0, -1.0))
    assert np.array_equal(step, expect_step)
    lin = eval_scalar(scalar(times, vals, "LINEAR"), t)
    expect_lin = np.interp(t, times, vals)  # clamps outside [0, 3] like glTF
    assert np.allclose(lin, expect_lin, atol=1e-15, rtol=0)
    assert lin[list(t).index(1.0)] == 5.0 and lin[list(t).index(3.0)] == -1.0  # exact at keys


def test_cubic_spline_reproduces_a_cubic_with_its_derivative_as_tangents():
    """Hermite segments with tangents = p'(t_k) are exactly the cubic p (spec Appendix C; t_d scales them)."""
    p = np.polynomial.Polynomial([0.3, -1.0, 2.5, -0.7])
    dp = p.deriv()
    times = np.array([0.0, 0.4, 1.5, 2.0])
    keys = np.stack([dp(times), p(times), dp(times)], axis=1)  # in-tangent, value, out-tangent
    s = scalar(times, keys, "CUBICSPLINE")
    t = np.linspace(0, 2, 401)
    assert np.max(np.abs(eval_scalar(s, t) - p(t))) < 1e-12
    # outside the range the first / last value holds, not the extrapolated cubic
    assert np.allclose(eval_scalar(s, [-1.0, 5.0]), [p(0.0), p(2.0)], atol=1e-15)


def test_cubic_tangents_matter():
    """Same values, different out-tangent: the curve changes by t_d (s^3 - 2s^2 + s) * db."""
    times = np.array([0.0, 2.0])
    a = np.array([[0, 1.0, 0], [0, 3.0, 0]])
    b = a.copy()
    b[0, 2] = 1.5
    t = np.linspace(0, 2, 9)
    s = t / 2
    diff = eval_scalar(scalar(times, b, "CUBICSPLINE"), t) - eval_scalar(scalar(times, a, "CUBICSPLINE"), t)
    assert np.allclose(diff, 2.0 * (s**3 - 2 * s**2 + s) * 1.5, atol=1e-14)


def rotation_angle(q, axis):
    """Signed angle of unit quaternions about ``axis`` (q assumed to rotate about it)."""
    return 2 * np.arctan2(q[..., :3] @ np.asarray(axis, float), q[..., 3])


@pytest.mark.parametrize("flip", [False, True])
def test_slerp_shortest_path_and_sign_flips(flip):
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    q = axis_quat(axis, [0.2, 1.4, 0.9])
    if flip:
        q[1] = -q[1]  # same rotation, opposite hemisphere: must still take the short arc
    s = KeyframeSampler(np.array([0.0, 1.0, 2.0]), q, "LINEAR")
    t = np.linspace(-0.5, 2.5, 31)
    _, _, qv, _ = TrackSet(quat_tracks=[(s, 0)]).evaluate(t)
    qv = qv[:, 0]
    assert np.allclose(np.linalg.norm(qv, axis=1), 1.0, atol=1e-15)
    qv = qv * np.sign(qv[:, 3:4])  # compare rotations, not signs
    expect = np.interp(t, [0, 1, 2], [0.2, 1.4, 0.9])
    assert np.allclose(rotation_angle(qv, axis), expect, atol=1e-12)


def test_slerp_tiny_angle_and_cubic_rotation_normalised():
    q = axis_quat((0, 0, 1), [0.0, 1e-9])
    s = KeyframeSampler(np.array([0.0, 1.0]), q, "LINEAR")
    _, _, qv, _ = TrackSet(quat_tracks=[(s, 0)]).evaluate([0.5])
    assert np.allclose(rotation_angle(qv[0, 0], (0, 0, 1)), 0.5e-9, atol=1e-20)
    keys = np.stack([np.zeros((2, 4)), axis_quat((0, 1, 0), [0.0, 2.0]), np.zeros((2, 4))], axis=1)
    c = KeyframeSampler(np.array([0.0, 1.0]), keys, "CUBICSPLINE")
    _, _, qv, _ = TrackSet(quat_tracks=[(c, 0)]).evaluate(np.linspace(0, 1, 11))
    assert np.allclose(np.linalg.norm(qv, axis=-1), 1.0, atol=1e-15)


def test_one_key_is_constant():
    for interp in ("STEP", "LINEAR", "CUBICSPLINE"):
        vals = [[0.0, 7.0, 0.0]] if interp == "CUBICSPLINE" else [7.0]
        assert np.all(eval_scalar(scalar([0.5], vals, interp), T_OUT) == 7.0)


def test_one_search_per_distinct_key_times(monkeypatch):
    """Vectorised over channels and keys: 3 tracks sharing key times -> one searchsorted, however many keys."""
    calls = []
    real = np.searchsorted
    monkeypatch.setattr(kf.np, "searchsorted", lambda *a, **k: calls.append(1) or real(*a, **k))
    times = np.linspace(0, 1, 1000)
    tracks = [(KeyframeSampler(times.copy(), np.random.default_rng(i).normal(size=(1000, 3)), "LINEAR"), c, 3 * i + c)
              for i in range(3) for c in range(3)]
    ts = TrackSet(tracks)
    assert len(ts.timelines) == 1
    ts.evaluate(np.linspace(0, 1, 100))
    assert len(calls) == 1


def node_model(samplers_channels, nodes=1):
    """A Model with ``nodes`` root nodes (no meshes) and one animation."""
    eye = np.eye(4)
    ns = [Node(name=f"n{i}", parent=-1, local=eye, world=eye, trs=(np.zeros(3), np.array([0, 0, 0, 1.0]), np.ones(3)))
          for i in range(nodes)]
    anims = []
    for name, chans in samplers_channels:
        a = Animation(name=name)
        for node, path, sampler in chans:
            a.samplers.append(sampler)
            a.channels.append(Channel(sampler=len(a.samplers) - 1, path=path, node=node))
        anims.append(a)
    return Model(path="<test>", nodes=ns, animations=anims)


def animated_world(model, count=1):
    world = World()
    return world, [world.create_entity(Transform(), ModelInstance(model)) for _ in range(count)]


def test_animator_set_time_and_playback_rules():
    slide = KeyframeSampler(np.array([0.0, 2.0]), np.array([[0.0, 0, 0], [4.0, 0, 0]]), "LINEAR")
    model = node_model([("slide", [(0, "translation", slide)])])
    world, (e,) = animated_world(model)
    anim = Animator(world, e)
    assert anim.animations == [("slide", 2.0)]
    pose = world.component_for_entity(e, Pose)
    for t, x in ((1.0, 2.0), (-3.0, 0.0), (7.0, 4.0)):  # outside the range: clamped
        anim.set_time(t)
        assert pose.node_world[0][0, 3] == x
    anim.set_time(0.0).play("slide", speed=2.0, loop=True)
    anim.update(0.75)  # t = 1.5
    assert np.isclose(pose.node_world[0][0, 3], 3.0)
    anim.update(0.5)  # t = 2.5 -> wraps to 0.5
    assert np.isclose(anim.time, 0.5) and np.isclose(pose.node_world[0][0, 3], 1.0)
    anim.play(speed=-1.0, loop=False)
    anim.update(1.0)
    assert anim.time == 0.0 and not anim.playing  # ran backwards into the start and stopped
    anim.play(speed=1.0, loop=False)
    anim.update(10.0)
    assert anim.time == 2.0 and not anim.playing and pose.node_world[0][0, 3] == 4.0
    anim.update(1.0)  # not playing: nothing moves
    assert anim.time == 2.0


def test_zero_duration_animation():
    still = KeyframeSampler(np.array([0.0]), np.array([[1.0, 2.0, 3.0]]), "LINEAR")
    model = node_model([("still", [(0, "translation", still)])])
    world, (e,) = animated_world(model)
    anim = Animator(world, e).play()
    assert anim.duration == 0.0
    for dt in (0.1, 5.0):
        anim.update(dt)
        assert anim.time == 0.0
    assert world.component_for_entity(e, Pose).node_world[0][:3, 3].tolist() == [1.0, 2.0, 3.0]
    update(world, 0.5)
    assert world.component_for_entity(e, AnimationState).time == 0.0


def test_switching_clips_restores_the_rest_pose():
    up = KeyframeSampler(np.array([0.0, 1.0]), np.array([[0, 1.0, 0], [0, 2.0, 0]]), "LINEAR")
    turn = KeyframeSampler(np.array([0.0, 1.0]), axis_quat((0, 0, 1), [0.0, np.pi / 2]), "LINEAR")
    model = node_model([("up", [(0, "translation", up)]), ("turn", [(1, "rotation", turn)])], nodes=2)
    world, (e,) = animated_world(model)
    anim = Animator(world, e, "up").set_time(1.0)
    pose = world.component_for_entity(e, Pose)
    assert pose.node_world[0][1, 3] == 2.0
    anim.play("turn")
    assert pose.node_world[0][1, 3] == 0.0  # node 0 back at rest under the other clip


def test_errors_are_config_errors():
    model = node_model([("a", [(0, "scale", KeyframeSampler(np.array([0.0]), np.ones((1, 3)), "STEP"))])])
    world, (e,) = animated_world(model)
    with pytest.raises(ConfigError, match="not found"):
        Animator(world, e, "walk")
    with pytest.raises(ConfigError, match="finite"):
        Animator(world, e).set_time(np.nan)
    with pytest.raises(ConfigError, match="no ModelInstance"):
        Animator(world, world.create_entity(Transform()))
    empty = Model(path="<none>", nodes=model.nodes)
    e2 = world.create_entity(ModelInstance(empty))
    with pytest.raises(ConfigError, match="no animations"):
        Animator(world, e2).play()
    inst = world.component_for_entity(e, ModelInstance)
    assert Animator(world, inst).entity == e  # a ModelInstance component names its entity


def test_batched_system_equals_single_evaluation():
    """100 instances at 100 different times in one AnimationSystem call == each posed alone."""
    model = skinned_tube(vertices=400, joints=12, morph_targets=3)
    world, ents = animated_world(model, 100)
    anims = [Animator(world, e).play(speed=0.37 + 0.013 * i) for i, e in enumerate(ents)]
    anims[7].pause()  # a paused one in the batch keeps its pose
    system = update(world, 0.0)
    for _ in range(3):
        system.update(world, 0.4)
    assert system.last_evaluated == 99
    poses = [world.component_for_entity(e, Pose) for e in ents]
    assert len({id(p.arrays) for p in poses}) == 1  # one block for the model
    model2 = skinned_tube(vertices=400, joints=12, morph_targets=3)  # same data, separate poses
    w2, e2 = animated_world(model2, 1)
    single = Animator(w2, e2[0])
    for a, p in zip(anims, poses):
        single.set_time(a.time)
        q = w2.component_for_entity(e2[0], Pose)
        # equal up to rounding: the hierarchy walk may associate products differently for 1 and 100 rows
        assert np.abs(p.node_world - q.node_world).max() < 1e-13 and np.abs(p.palette - q.palette).max() < 1e-13
        assert np.array_equal(p.weights, q.weights) and np.array_equal(p.rotation, q.rotation)
    assert anims[7].time == 0.0


def test_hundred_morph_targets_animated(builder, tmp_path):
    rng = np.random.default_rng(3)
    deltas = rng.normal(size=(100, 4, 3)).astype(np.float32)
    morph_square(builder, list(deltas))
    w = rng.uniform(0, 1, size=(3, 100))
    add_animation(builder, [(0, "weights", [0.0, 1.0, 2.0], w, "LINEAR")])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = load_model(builder.write(tmp_path / "m100.gltf"))
    world, (e,) = animated_world(model)
    Animator(world, e).set_time(1.25)
    pose = world.component_for_entity(e, Pose)
    expect = 0.75 * w[1] + 0.25 * w[2]
    assert np.allclose(pose.morph_weights(0), expect, atol=1e-7)  # float32 keys
    from benzin.scene.skinning_reference import morph

    p, _, _ = morph(model.meshes[0].primitives[0], pose.morph_weights(0))
    base = model.meshes[0].primitives[0].positions.astype(float)
    w_now = pose.morph_weights(0)
    assert np.allclose(p, base + sum(w_now[t] * deltas[t].astype(float) for t in range(100)), atol=1e-12)
