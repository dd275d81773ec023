"""Pinned texture call sites (gpu/texture_pins.py): a core slot whose textures all live in one pool is sampled
from that pool alone; a slot with textures in two pools keeps the switch; adding a model that splits a slot's
pools recompiles its draws. Albedo against the textures' colours (+-2/255), and the pinned frame equal to the
unpinned one (texture_pins="off") bit for bit."""

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Primitive, TextureRef

RED, BLUE = (255, 0, 0), (0, 0, 255)


def quad(colour, side: int, x: float) -> Model:
    """A 1x2 quad at ``x`` whose base colour is a side x side texture of ``colour`` (its pool: that size)."""
    pos = np.array([[-0.5, -1, 0], [0.5, -1, 0], [0.5, 1, 0], [-0.5, 1, 0]], np.float32) + [x, 0, 0]
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    prim = Primitive(positions=pos, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)), texcoord0=uv, material=0)
    tex = np.zeros((side, side, 4), np.uint8)
    tex[...] = (*colour, 255)
    mr = np.full((4, 4, 4), 255, np.uint8)  # metal-rough: every model's in the one 4x4 linear pool
    mat = Material(base_color_texture=TextureRef(image=0), metallic_roughness_texture=TextureRef(image=1))
    return Model(path=f"quad-{side}", meshes=[Mesh("q", [prim])], materials=[mat],
                 images=[Image("c", tex), Image("mr", mr)], instances=[MeshInstance(0, np.eye(4))])


def albedo(r, world):
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    img = r.render(world, cam).read()[..., :3].astype(int)
    return img, (tuple(img[16, 8]), tuple(img[16, 24]))


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility", "compute"])
def test_pins_follow_the_pools_and_leave_the_image_unchanged(geometry):
    """The raster G-buffer's draws and the visibility and compute-raster resolves' kernel (passes/common.py
    MaterialComputePipeline) alike: pinned, then recompiled when a new model splits a slot's pools."""
    world = World()
    world.create_entity(Transform(), ModelInstance(quad(RED, 4, -0.5)))
    r = Renderer(None, (32, 32), RenderSettings(view="albedo", texture_pins="on", geometry=geometry), timers=False)
    _, (left, _) = albedo(r, world)
    pools = r.scene.materials.slot_pools()
    assert pools[0] is not None and pools[1] is not None and pools[2:] == [None, None, None]
    assert np.abs(np.array(left) - RED).max() <= 2
    # (64: a pool shape the GL suite already holds; GL stops at 8 pool shapes per device, one device per process)
    world.create_entity(Transform(), ModelInstance(quad(BLUE, 64, 0.5)))  # base colour now in two pools
    _, (left, right) = albedo(r, world)
    pools = r.scene.materials.slot_pools()
    assert pools[0] is None and pools[1] is not None  # the switch for base colour, metal-rough still pinned
    assert np.abs(np.array(left) - RED).max() <= 2 and np.abs(np.array(right) - BLUE).max() <= 2, (left, right)
    shader = "gbuffer.wgsl" if geometry == "raster" else "vis_resolve.wgsl"
    pinned_configs = [dict(c.defines) for c in r.device.pipelines._pipelines  # (the compute path's: VIS_BUFFER)
                      if c.shader == shader and "TEXTURE_CASES" in dict(c.defines)
                      and ("VIS_BUFFER" in dict(c.defines)) == (geometry == "compute")]
    assert any(d.get("TEXTURE_PIN1") == str(pools[1] + 1) and "TEXTURE_PIN0" not in d for d in pinned_configs)
    pinned, _ = albedo(r, world)
    r.close()
    off = Renderer(None, (32, 32), RenderSettings(view="albedo", texture_pins="off", geometry=geometry), timers=False)
    unpinned, _ = albedo(off, world)
    assert np.array_equal(pinned, unpinned)
    off.close()
