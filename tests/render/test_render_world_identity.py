"""A renderer recognises a World by its never-reused ``uid``, not by ``id(world)``: a new World that
CPython places at a freed World's address (same id, same version) must not be drawn with the dead
world's draws, and a deep copy is another World too."""

import copy

import numpy as np
import pytest

from benzin.scene import World


def test_world_uid_is_unique_and_copies_get_their_own():
    a = World()
    a.create_entity()
    b = copy.deepcopy(a)
    assert b.uid != a.uid and b.version == a.version
    seen = {a.uid, b.uid}
    for _ in range(50):  # freed and re-made worlds reuse addresses, never uids
        w = World()
        assert w.uid not in seen
        seen.add(w.uid)
        del w


@pytest.mark.gpu
def test_a_new_world_at_a_freed_worlds_address_gets_its_own_draws(device, ref):
    from benzin.render.extraction import SceneGPU
    from benzin.scene import ModelInstance, Transform, cube, uv_sphere
    from benzin.scene.primitives import model_from_primitives

    scene = SceneGPU(device)
    world = ref.world_of((cube(1.0), ref.material()))
    scene.sync(world)
    cube_triangles = scene.triangles
    old_id, old_version = id(world), world.version
    # What CPython does when a freed World's memory is handed to a new World, made deterministic:
    # the same address initialised afresh (whether the allocator reuses the slot at once varies).
    world.__dict__.clear()
    World.__init__(world)
    world.create_entity(Transform(), ModelInstance(model_from_primitives([uv_sphere(0.5, 8, 16)], [ref.material()])))
    assert (id(world), world.version) == (old_id, old_version)  # the old key would have matched
    scene.sync(world)
    assert cube_triangles == 12 and scene.triangles == 8 * 16 * 2 - 2 * 16, "stale draws of the old world"
    scene.release()
