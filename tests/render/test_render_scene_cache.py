"""Models that no entity shows any more leave the GPU: their geometry-pool space and descriptor
texture layers are freed and reused (the sandbox loads dropped files one after another)."""

import numpy as np
import pytest

from benzin.render.api.default_scene import asset_path, floor_model
from benzin.render.renderer import Renderer
from benzin.scene import ModelInstance, PerspectiveCamera, Transform, World, load_model


@pytest.mark.gpu
def test_replaced_model_is_freed_and_the_rest_still_renders():
    helmet = load_model(asset_path("DamagedHelmet.glb"))
    floor = floor_model(4.0)
    world = World()
    world.create_entity(Transform(), ModelInstance(floor))
    e = world.create_entity(Transform(translation=np.array([0.0, 1.0, 0.0])), ModelInstance(helmet))
    cam = PerspectiveCamera(1.0, 1.0, 0.05)
    cam.look_at((0.0, 1.5, 4.0), (0.0, 0.8, 0.0))
    r = Renderer(None, (48, 48), timers=False)
    layers_before = len(r.scene.materials.descriptors)  # the device's shared tables may hold other renderers' textures
    with_helmet = r.render(world, cam).read()
    pool, mats = r.scene.geometry, r.scene.materials
    assert pool.vertex_count == floor.meshes[0].primitives[0].vertex_count + helmet.meshes[0].primitives[0].vertex_count
    assert len(mats.descriptors) - layers_before == 4  # the helmet's five images, occlusion merged into metal-rough

    world.delete_entity(e, immediate=True)
    floor_only = r.render(world, cam).read()
    assert pool.vertex_count == floor.meshes[0].primitives[0].vertex_count  # helmet geometry dropped
    assert len(mats.descriptors) == layers_before  # its texture layers are free again
    assert mats.count == 2  # the default material + the floor's
    assert np.abs(floor_only.astype(int) - with_helmet).max() > 0  # the helmet is really gone ...
    w2 = World()
    w2.create_entity(Transform(), ModelInstance(floor))
    r2 = Renderer(None, (48, 48), timers=False)
    fresh = r2.render(w2, cam).read()
    assert np.abs(floor_only.astype(int) - fresh).max() <= 1  # ... and what is left renders as from scratch
    r2.close()
    r.close()
    assert len(mats.descriptors) == layers_before
