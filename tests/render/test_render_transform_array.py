"""TransformArray draws exactly what N Transforms draw: the same draw records and pixels, before and after
moving them (in place + mark_dirty against assigning each Transform)."""

import numpy as np
import pytest

from benzin.scene import ModelInstance, Transform, World
from benzin.scene.transform_array import TransformArray


def _rows(n, seed=0):
    rng = np.random.default_rng(seed)
    t = rng.normal(size=(n, 3)) * 2.0
    q = rng.normal(size=(n, 4))
    s = rng.uniform(0.2, 1.5, size=(n, 3))
    s[::7, 0] *= -1.0  # some mirrored rows (their own batch: clockwise winding)
    return t, q, s


def _individual(world, t, q, s, parent=None):
    return [world.create_entity(Transform(translation=t[i], rotation=q[i], scale=s[i], parent=parent))
            for i in range(len(t))]


@pytest.mark.gpu
def test_draw_records_and_pixels_equal_individual_transforms(ref):
    from benzin.scene import cube
    from benzin.scene.primitives import model_from_primitives

    n = 60
    t, q, s = _rows(n, seed=1)
    t *= 0.4
    s *= 0.25
    model = model_from_primitives([cube(1.0)], [ref.material((0.7, 0.5, 0.3))])
    place = Transform(translation=np.array([0.1, 0.0, -0.2]), rotation=np.array([0.0, 0.3, 0.0, 0.95]))
    one = World()
    parent = one.create_entity(place)
    ents = _individual(one, t, q, s, parent)
    for e in ents:
        one.add_component(e, ModelInstance(model))
    bulk = World()
    arr = TransformArray(t, q, s)
    bulk.create_entity(Transform(translation=place.translation, rotation=place.rotation), arr, ModelInstance(model))
    cam = ref.camera((0.0, 1.5, 3.5), (0.0, 0.0, 0.0))
    r1, r2 = ref.renderer((48, 40), ambient=0.6), ref.renderer((48, 40), ambient=0.6)
    img1, img2 = r1.render(one, cam).read(), r2.render(bulk, cam).read()
    assert r2.scene.draw_count == n and len(r2.scene.batches) == 2  # plain and mirrored rows
    assert np.array_equal(img1, img2)

    def records(r):  # draw records in a canonical order (batches may list rows differently)
        rec = r.scene._records.rec
        return rec[np.lexsort(rec["world_from_model"].reshape(len(rec), -1).T)]

    assert np.array_equal(records(r1), records(r2))
    # Moving them: in place + mark_dirty, against the same move of the individual transforms.
    arr.translation[:, 1] += 0.3
    arr.mark_dirty()
    for e in ents:
        tr = one.component_for_entity(e, Transform)
        tr.translation = tr.translation + np.array([0.0, 0.3, 0.0])
    moved1, moved2 = r1.render(one, cam).read(), r2.render(bulk, cam).read()
    assert np.array_equal(moved1, moved2) and not np.array_equal(moved2, img2)
    r1.close()
    r2.close()
