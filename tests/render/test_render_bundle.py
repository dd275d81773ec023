"""The G-buffer pass is recorded into a render bundle once and replayed: moving transforms (buffer
writes) must not re-record it; a structural change (a new entity) must. This is what keeps the
per-frame CPU cost independent of the draw count."""

import numpy as np
import pytest

from benzin.render.api.default_scene import floor_model
from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import ModelInstance, PerspectiveCamera, Transform, World, cube


@pytest.mark.gpu
def test_bundle_recorded_once_and_again_only_on_structure_change():
    from benzin.scene.model import Material, Mesh, MeshInstance, Model

    prim = cube(0.2)
    prim.material = 0
    box = Model(path="box", meshes=[Mesh("b", [prim])], materials=[Material()], instances=[MeshInstance(0, np.eye(4))])
    world = World()
    world.create_entity(Transform(), ModelInstance(floor_model(4.0)))
    moving = [Transform(translation=np.array([x, 0.2, 0.0])) for x in (-1.0, 0.0, 1.0)]
    for t in moving:
        world.create_entity(t, ModelInstance(box))
    cam = PerspectiveCamera(1.0, 1.0, 0.05)
    cam.look_at((0.0, 2.0, 4.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (32, 32), RenderSettings(geometry="raster"), timers=False)
    first = r.render(world, cam).read()
    gbuffer = r.passes["gbuffer"]
    for k in range(3):
        for t in moving:
            t.translation = t.translation + np.array([0.0, 0.0, 0.3])
        moved = r.render(world, cam).read()
    assert gbuffer.bundle_recordings == 1
    assert np.abs(moved.astype(int) - first).max() > 0  # the boxes really moved (through the draw buffer)
    world.create_entity(Transform(translation=np.array([0.0, 0.5, 1.0])), ModelInstance(box))
    r.render(world, cam)
    assert r.passes["gbuffer"] is gbuffer  # same permutations: the plan is kept ...
    assert gbuffer.bundle_recordings == 2  # ... and only the bundle is re-recorded
