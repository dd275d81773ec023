"""TransformArray (the bulk transform path) gives exactly what N Transforms give: world matrices bit for bit
(rows parented to the entity's Transform, or at the root); edits in place after mark_dirty() count;
bad input is one ConfigError. Draw records and pixels: tests/render/test_render_transform_array.py."""

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.scene import ModelInstance, Transform, World
from benzin.scene import transforms as transform_system
from benzin.scene.transform_array import TransformArray, world_matrices


def _rows(n, seed=0, mirror=True):
    rng = np.random.default_rng(seed)
    t = rng.normal(size=(n, 3)) * 2.0
    q = rng.normal(size=(n, 4))
    s = rng.uniform(0.2, 1.5, size=(n, 3))
    if mirror:
        s[::7, 0] *= -1.0  # some mirrored rows (their own batch: clockwise winding)
    return t, q, s


def _individual(world, t, q, s, parent=None):
    return [world.create_entity(Transform(translation=t[i], rotation=q[i], scale=s[i], parent=parent))
            for i in range(len(t))]


@pytest.mark.parametrize("parented", [False, True])
def test_world_matrices_equal_parented_transforms_bit_for_bit(parented):
    t, q, s = _rows(300)
    world = World()
    place = Transform(translation=np.array([1.0, -2.0, 0.5]), rotation=np.array([0.2, 0.4, -0.1, 0.9]),
                      scale=np.array([1.5, 0.7, 2.0]))
    parent = world.create_entity(place) if parented else None
    ents = _individual(world, t, q, s, parent)
    ts = transform_system.update(world)
    want = np.stack([ts.world_matrix(e) for e in ents])
    got = world_matrices(TransformArray(t, q, s), ts.world_matrix(parent) if parented else None)
    assert np.array_equal(got, want)


def test_edits_validation_and_versions():
    arr = TransformArray(count=4)
    assert np.array_equal(arr.rotation, np.tile([0.0, 0.0, 0.0, 1.0], (4, 1))) and np.all(arr.scale == 1.0)
    v = arr.version
    arr.translation[:, 1] += 1.0
    arr.mark_dirty()
    arr.scale = np.full((4, 3), 2.0)  # assigning a whole array marks it dirty by itself
    assert arr.version == v + 2 and np.all(world_matrices(arr)[:, 1, 3] == 1.0)
    arr.rotation = (0.0, 0.0, 0.0, 1.0)  # one row broadcast to all
    with pytest.raises(ConfigError, match=r"TransformArray.translation: expected shape \(4, 3\)"):
        arr.translation = np.zeros((5, 3))
    with pytest.raises(ConfigError, match="NaN or Inf"):
        TransformArray(translation=np.full((2, 3), np.nan))
    with pytest.raises(ConfigError, match="count=N"):
        TransformArray()
