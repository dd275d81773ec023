import numpy as np
import pytest

from benzin.scene import (
    DirectionalLight, PointLight, SpotLight, Transform, TransformSystem, World, gather_lights, update,
)
from benzin.scene.mathutil import compose_trs, quat_to_matrix


def rot_y(deg):
    a = np.radians(deg)
    return np.array([0, np.sin(a / 2), 0, np.cos(a / 2)])


def test_trs_order_and_normal_matrix():
    w = World()
    t = Transform(translation=(1, 2, 3), rotation=rot_y(90), scale=(2, 1, 1))
    e = w.create_entity(t)
    sys = update(w)
    T = np.eye(4)
    T[:3, 3] = (1, 2, 3)
    R = np.eye(4)
    R[:3, :3] = quat_to_matrix(rot_y(90))
    S = np.diag([2.0, 1, 1, 1])
    M = sys.world_matrix(e)
    assert np.allclose(M, T @ R @ S)
    assert not np.allclose(M, T @ S @ R)
    assert np.allclose(sys.normal_matrix(e), np.linalg.inv(M[:3, :3]).T)
    assert M.dtype == np.float64


def test_hierarchy_and_dirty_subtree_counts():
    w = World()
    sys = TransformSystem()
    w.add_processor(sys)
    root = w.create_entity(Transform(translation=(1, 0, 0)))
    child = w.create_entity(Transform(translation=(0, 1, 0), parent=root))
    grand = w.create_entity(Transform(scale=(2, 2, 2), parent=child))
    other = w.create_entity(Transform(translation=(5, 5, 5)))
    # create the child before its parent in id order too: parents must still come first
    late_parent = w.create_entity(Transform(translation=(0, 0, 7)))
    w.component_for_entity(other, Transform).parent = late_parent
    w.process(0.0)
    assert sys.last_recomputed == 5
    assert np.allclose(sys.world_matrix(grand)[:3, 3], (1, 1, 0))
    assert np.allclose(sys.world_matrix(grand)[:3, :3], 2 * np.eye(3))
    assert np.allclose(sys.world_matrix(other)[:3, 3], (5, 5, 12))
    v = sys.version
    w.process(0.0)
    assert sys.last_recomputed == 0 and sys.version == v  # nothing changed: no work, no version bump
    w.component_for_entity(child, Transform).translation = (0, 2, 0)
    w.process(0.0)
    assert sys.last_recomputed == 2  # child + grandchild only
    assert sys.version == v + 1
    assert np.allclose(sys.world_matrix(grand)[:3, 3], (1, 2, 0))
    tr = w.component_for_entity(root, Transform)
    tr.translation[0] = 10  # in-place edit needs mark_dirty
    tr.mark_dirty()
    w.process(0.0)
    assert sys.last_recomputed == 3
    assert np.allclose(sys.world_matrix(grand)[:3, 3], (10, 2, 0))


def test_many_entities_vectorised_matches_reference():
    rng = np.random.default_rng(1)
    w = World()
    ents, ts = [], []
    for i in range(200):
        q = rng.normal(size=4)
        t = Transform(translation=rng.normal(size=3), rotation=q / np.linalg.norm(q), scale=rng.uniform(0.5, 2, 3),
                      parent=ents[rng.integers(len(ents))] if ents and i % 3 else None)
        ents.append(w.create_entity(t))
        ts.append(t)
    sys = update(w)
    ref = {}
    for e, t in zip(ents, ts):
        local = compose_trs(t.translation, t.rotation, t.scale)
        ref[e] = local if t.parent is None else ref[t.parent] @ local
        assert np.allclose(sys.world_matrix(e), ref[e])


def test_parent_cycle_raises_and_missing_parent_is_root():
    w = World()
    a = w.create_entity(Transform())
    b = w.create_entity(Transform(parent=a))
    w.component_for_entity(a, Transform).parent = b
    with pytest.raises(ValueError, match="cycle"):
        update(w)
    w2 = World()
    c = w2.create_entity(Transform(translation=(1, 0, 0), parent=12345))
    assert np.allclose(update(w2).world_matrix(c)[:3, 3], (1, 0, 0))


def test_euler_round_trip():
    t = Transform.from_euler(0.3, -1.2, 0.4)
    assert np.allclose(t.to_euler(), (0.3, -1.2, 0.4))
    t.set_euler(0.0, np.pi / 2, 0.0)
    # yaw +90° about +Y turns -Z into -X
    assert np.allclose(quat_to_matrix(t.rotation) @ (0, 0, -1), (-1, 0, 0))


def test_light_positions_and_directions():
    w = World()
    sys = TransformSystem()
    w.add_processor(sys)
    parent = w.create_entity(Transform(translation=(0, 5, 0)))
    p = w.create_entity(PointLight(intensity=10), Transform(translation=(1, 0, 0), parent=parent))
    s = w.create_entity(SpotLight(), Transform(rotation=rot_y(90)))
    d = w.create_entity(DirectionalLight(direction=(0, -1, 0)))
    w.process(0)
    lights = {lv.entity: lv for lv in gather_lights(w, sys)}
    assert np.allclose(lights[p].position, (1, 5, 0))
    assert np.allclose(lights[s].direction, (-1, 0, 0))
    assert np.allclose(lights[d].direction, (0, -1, 0))


def test_dirty_tracking_is_per_world():
    """Updating World A must not drop World B's pending change (the dirty set was once process-wide:
    A's update of a parent with 5 children cleared it, and B's moved entity kept its old matrix)."""
    a, b = World(), World()
    parent = Transform()
    a.create_entity(parent)
    pe = next(e for e, t in a.get_component(Transform) if t is parent)
    for i in range(5):
        a.create_entity(Transform(translation=(i, 0, 0), parent=pe))
    moved = Transform()
    eb = b.create_entity(moved)
    update(a)
    update(b)
    parent.translation = (0, 1, 0)
    moved.translation = (0, 0, 7)
    update(a)
    sys_b = update(b)
    assert sys_b.world_matrix(eb)[2, 3] == 7.0
    assert update(a).last_recomputed == 0 and update(b).last_recomputed == 0  # nothing left pending


def test_copied_and_pickled_worlds_track_their_own_changes():
    """Dirty tracking uses weak references; a deep-copied or pickled World (batch rendering sends
    worlds to workers) starts watching its own transforms and never touches the original's."""
    import copy
    import pickle

    w = World()
    e = w.create_entity(Transform(translation=(1, 2, 3)))
    update(w)
    for clone in (copy.deepcopy(w), pickle.loads(pickle.dumps(w))):
        clone.component_for_entity(e, Transform).translation = (0, 0, 5)
        assert update(clone).world_matrix(e)[2, 3] == 5.0
        assert update(w).world_matrix(e)[2, 3] == 3.0


def test_deep_chain_created_children_first_is_linear():
    """A 100k-deep parent chain listed child before parent: the depth walk used ``j in path`` on a
    list, so the first walk was quadratic (~5e9 comparisons, minutes). The hierarchy order alone is
    rebuilt here (the rows _rebuild reads: entity and parent) in a child process that must finish."""
    import subprocess
    import sys

    code = (
        "from types import SimpleNamespace as N\n"
        "from benzin.scene.transforms import TransformSystem\n"
        "n = 100_000\n"
        "rows = [(i, N(parent=i + 1 if i + 1 < n else None)) for i in range(n)]\n"
        "s = TransformSystem(); s._rebuild(rows)\n"
        "assert len(s._levels) == n and s._levels[-1].tolist() == [0]\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
