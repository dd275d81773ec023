"""A static frame's CPU cost, counted (counts are exact where timings on a shared CI host are not): the
Python function calls and wgpu API calls of one frame stay under budget and do not grow with the
number of draws (10 vs 1,000 entities: the opaque batches replay as one render bundle, uniforms are
one buffer write, pass descriptors are built once). Times: ``benzin bench --scene cpu``."""

import numpy as np
import pytest

from benzin.bench.callcount import count_static_frame

pytestmark = pytest.mark.gpu

# Budgets for the default settings with GPU timers (lavapipe: raster G-buffer, compute lighting and
# tonemap). Measured 32 wgpu / 575 Python calls when these budgets were set (main before issue #17, on
# the default scene, counted the same way: 39 wgpu / 914 Python calls); a regression past them fails here.
# Python 620 -> 630 with RenderSettings.texture_pins (issue #21): its per-frame resolution (the setting, the
# adapter's default, the descriptor manager's setter) measured 624-626 calls.
WGPU_BUDGET = 34
PYTHON_BUDGET = 630


def _scene(n):
    from benzin.scene import ModelInstance, PerspectiveCamera, Transform, World, cube
    from benzin.scene.model import Material
    from benzin.scene.primitives import model_from_primitives

    world = World()
    model = model_from_primitives([cube(0.1)], [Material()])
    for i in range(n):
        world.create_entity(Transform(translation=np.array([i % 40 * 0.2 - 4.0, 0.0, i // 40 * 0.2 - 4.0])),
                            ModelInstance(model))
    cam = PerspectiveCamera()
    cam.look_at((0.0, 5.0, 8.0), (0.0, 0.0, 0.0))
    return world, cam


def _counted_frame(n, timers=True):
    from benzin.render.renderer import Renderer

    world, cam = _scene(n)
    r = Renderer(None, (32, 24), timers=timers)
    for _ in range(10):  # plan compiled, bundles recorded, timer slots and descriptors all made
        r.render(world, cam)
    calls = count_static_frame(r, world, cam)
    r.close()
    return calls


def test_static_frame_calls_are_under_budget_and_flat_in_the_draw_count():
    few, many = _counted_frame(10), _counted_frame(1000)
    assert many.wgpu == few.wgpu and many.python == few.python, (few.to_dict(), many.to_dict())
    assert few.wgpu <= WGPU_BUDGET, few.to_dict()
    assert few.python <= PYTHON_BUDGET, few.to_dict()
    # No per-draw work at all: nothing that records draws runs in a static frame.
    assert not {"draw_indexed", "set_pipeline", "set_index_buffer"} & {k.split(".")[-1] for k in many.by_wgpu_call
                                                                       if "Bundle" in k}


def test_without_timers_a_frame_is_cheaper_still():
    with_timers, without = _counted_frame(10), _counted_frame(10, timers=False)
    assert without.wgpu < with_timers.wgpu and without.python < with_timers.python
