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


def _order(rec):
    """A canonical order of draw records (by their world matrix rows and translation remainder)."""
    keys = np.concatenate([rec[k].reshape(len(rec), -1) for k in ("model_x", "model_y", "model_z",
                                                                  "translation_lo")], axis=1)
    return np.lexsort(keys.T)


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
        return rec[_order(rec)]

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


@pytest.mark.gpu
def test_array_of_an_instanced_node_draws_rows_times_placements(ref):
    """One path for "an entity with N placements": a TransformArray (n rows) of a model whose node has an
    EXT_mesh_gpu_instancing (k, 4, 4) array draws n x k instances, the same records and pixels as n
    parented entities each showing the instanced model."""
    from benzin.scene import cube
    from benzin.scene.model import MeshInstance
    from benzin.scene.primitives import model_from_primitives

    n = 12
    t, q, s = _rows(n, seed=3)
    t *= 0.4
    s *= 0.2
    model = model_from_primitives([cube(1.0)], [ref.material((0.3, 0.6, 0.4))])
    placements = np.stack([np.eye(4)] * 3)
    placements[1, :3, 3] = (0.5, 0.0, 0.0)
    placements[2, :3, :3] = np.diag([-1.0, 0.7, 1.0])  # a mirrored placement: the winding splits per draw
    placements[2, :3, 3] = (0.0, 0.6, 0.0)
    model.instances = [MeshInstance(0, np.eye(4), worlds=placements)]
    place = Transform(translation=np.array([0.0, -0.2, 0.1]))
    one = World()
    parent = one.create_entity(place)
    for e in _individual(one, t, q, s, parent):
        one.add_component(e, ModelInstance(model))
    bulk = World()
    bulk.create_entity(Transform(translation=place.translation), TransformArray(t, q, s), ModelInstance(model))
    cam = ref.camera((0.0, 1.5, 3.5), (0.0, 0.0, 0.0))
    r1, r2 = ref.renderer((48, 40), ambient=0.6), ref.renderer((48, 40), ambient=0.6)
    img1, img2 = r1.render(one, cam).read(), r2.render(bulk, cam).read()
    assert r1.scene.draw_count == r2.scene.draw_count == 3 * n
    assert len(r2.scene.batches) == 2  # plain and mirrored (row x placement) draws
    rec1, rec2 = r1.scene._records.rec, r2.scene._records.rec
    assert np.array_equal(rec1[_order(rec1)], rec2[_order(rec2)])
    assert np.array_equal(img1, img2) and (img2[..., :3].max(axis=2) > 20).sum() > 50
    r1.close()
    r2.close()
