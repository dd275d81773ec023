"""Long runs must not leak (issue 11 item 2): the one-call API frees the renderer it makes, and a
new model in a new World each frame frees the old one at once, without waiting for the cyclic GC.

The cyclic GC is switched off while measuring, so anything kept alive only by a reference cycle
shows up as a leak here, as it did in production (full collections are rare when the garbage is
mostly big numpy arrays and GPU objects, which the GC does not count).
"""

import gc
import weakref

import numpy as np
import pytest
import wgpu

from benzin.render.api import render_to_array, render_to_png
from benzin.render.renderer import Renderer
from benzin.scene import ModelInstance, PerspectiveCamera, Transform, World
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, TextureRef
from benzin.scene.primitives import quad


def textured_model(seed=0) -> Model:
    prim = quad(1.0, plane="xy")
    prim.material = 0
    pixels = np.random.default_rng(seed).integers(0, 255, (64, 64, 4), dtype=np.uint8)
    mat = Material(base_color_texture=TextureRef(image=0), normal_texture=TextureRef(image=1), metallic_factor=0.0)
    return Model(path=f"quad{seed}", meshes=[Mesh("q", [prim])], materials=[mat],
                 instances=[MeshInstance(0, np.eye(4))],
                 images=[Image("c", pixels), Image("n", pixels.copy())])


def world_with(model) -> World:
    w = World()
    w.create_entity(Transform(), ModelInstance(model))
    return w


def camera():
    cam = PerspectiveCamera(aspect=1.0)
    cam.look_at((0.0, 0.0, 2.5), (0.0, 0.0, 0.0))
    return cam


def gpu_objects():
    d = wgpu.diagnostics.object_counts.get_dict()
    return {k: v["count"] for k, v in d.items() if k != "total"}, d["total"]["resource_mem"]


@pytest.fixture
def no_cyclic_gc():
    gc.collect()
    gc.disable()
    yield
    gc.enable()


@pytest.mark.gpu
def test_one_call_api_frees_what_it_made(tmp_path, no_cyclic_gc):
    render_to_array(world_with(textured_model()), camera(), size=(32, 32))  # warm: pipelines, shaders
    before = gpu_objects()
    for k in range(3):
        render_to_array(world_with(textured_model(k)), camera(), size=(32, 32))
        render_to_png(world_with(textured_model(k)), tmp_path / "o.png", size=(32, 32), camera=camera())
        assert gpu_objects() == before, k


@pytest.mark.gpu
def test_new_model_in_new_world_every_frame_is_freed_at_once(no_cyclic_gc):
    r = Renderer(None, (32, 32), timers=False)
    alive = []
    for k in range(4):
        model = textured_model(k)
        r.render(world_with(model), camera()).read()
        alive.append(weakref.ref(model))
        del model
        if k:
            assert alive[k - 1]() is None, f"model of frame {k - 1} still alive"
    counts = gpu_objects()
    r.render(world_with(textured_model(9)), camera()).read()
    assert gpu_objects()[0] == counts[0]
    r.close()


@pytest.mark.gpu
def test_renderer_dropped_without_close_leaves_nothing_pending(no_cyclic_gc):
    """Fence slots live on the device's shared queue: each frame signals one, and a renderer that
    is dropped without close() never waits for them, so they used to pile up (2 buffers a frame)."""
    world = world_with(textured_model())

    def one_frame():
        Renderer(None, (16, 16)).render(world, camera()).read()

    for _ in range(6):  # the shared fence settles at one or two slots in flight
        one_frame()
    before = gpu_objects()[0]
    for _ in range(6):
        one_frame()
    after = gpu_objects()[0]
    # The shared fence keeps a pool of slots as deep as the most frames ever in flight at once: under load (CI runs
    # the GL suite beside the lavapipe one) that high-water mark can rise by one slot, 2 buffers, between the two
    # counts; the pile-up this guards against added 2 buffers a frame, 12 over these 6.
    assert after["Buffer"] <= before["Buffer"] + 2 and after["QuerySet"] <= before["QuerySet"], (before, after)


@pytest.mark.gpu
def test_shared_image_is_uploaded_once():
    """A file listing one image URI 20 times shares the decoded pixels; the GPU gets one layer."""
    model = textured_model()
    model.images = [model.images[0]] * 20
    model.materials = [Material(base_color_texture=TextureRef(image=k), metallic_factor=0.0) for k in range(20)]
    model.meshes[0].primitives[0].material = 19
    r = Renderer(None, (16, 16), timers=False)
    r.render(world_with(model), camera()).read()
    assert len(r.scene.materials.handles[id(model)]) == 1
    r.close()
