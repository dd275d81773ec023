"""Occlusion read from the metal-rough texture's red channel (render/extraction/orm_pack.py): the occlusion,
roughness and metalness views equal the textures' values (+-2/255) for a material whose two images were
merged at upload (one sample) beside one whose images differ in shape (two samples), on both geometry paths
(the visibility path's UBER kernel samples the occlusion slot itself)."""

import numpy as np
import pytest

from benzin.render.extraction.orm_pack import FEATURE_OCCLUSION_IN_MR, occlusion_in_mr, packed_pixels
from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Primitive, TextureRef

MR = (10, 128, 200)  # R unused by glTF (and must not leak into the occlusion), roughness G, metalness B


def quad(ao_value: int, ao_side: int, x: float) -> Model:
    pos = np.array([[-0.5, -1, 0], [0.5, -1, 0], [0.5, 1, 0], [-0.5, 1, 0]], np.float32) + [x, 0, 0]
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    prim = Primitive(positions=pos, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)), texcoord0=uv, material=0)
    mr = np.zeros((4, 4, 4), np.uint8)
    mr[...] = (*MR, 255)
    ao = np.zeros((ao_side, ao_side, 4), np.uint8)
    ao[...] = (ao_value, 7, 7, 255)
    mat = Material(metallic_roughness_texture=TextureRef(image=0), occlusion_texture=TextureRef(image=1))
    return Model(path=f"orm-{ao_side}", meshes=[Mesh("q", [prim])], materials=[mat],
                 images=[Image("mr", mr), Image("ao", ao)], instances=[MeshInstance(0, np.eye(4))])


def test_sharing_rules():
    m = quad(64, 4, 0.0)
    mat, images = m.materials[0], m.images
    assert occlusion_in_mr(mat, images)
    assert not occlusion_in_mr(mat, quad(64, 8, 0.0).images)  # shapes differ
    mat.occlusion_texture.texcoord = 1
    assert not occlusion_in_mr(mat, images)
    mat.occlusion_texture.texcoord = 0
    mat.occlusion_texture.transform = np.diag([2.0, 1.0, 1.0])
    assert not occlusion_in_mr(mat, images)
    mat.occlusion_texture = TextureRef(image=0)  # one ORM image for both
    assert occlusion_in_mr(mat, images)
    packed = packed_pixels(images[0].pixels, np.full((4, 4, 4), 99, np.uint8))
    assert (packed[..., 0] == 99).all() and (packed[..., 1:] == images[0].pixels[..., 1:]).all()


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_views_equal_the_textures(geometry):
    world = World()
    world.create_entity(Transform(), ModelInstance(quad(64, 4, -0.5)))  # merged: one sample
    # (64: a pool shape the GL suite already holds; GL stops at 8 pool shapes per device, one device per process)
    world.create_entity(Transform(), ModelInstance(quad(32, 64, 0.5)))  # shapes differ: two samples
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (32, 32), RenderSettings(view="occlusion", geometry=geometry), timers=False)
    got = {}
    for view in ("occlusion", "roughness", "metalness"):
        r.settings.view = view
        img = r.render(world, cam).read()[..., 0].astype(int)
        got[view] = (img[16, 8], img[16, 24])
    assert sorted(FEATURE_OCCLUSION_IN_MR in b.features for b in r.scene.batches) == [False, True]
    assert sorted(len(h) for h in r.scene.materials.handles.values()) == [1, 2]  # merged: its two images not uploaded
    want = {"occlusion": (64, 32), "roughness": (MR[1], MR[1]), "metalness": (MR[2], MR[2])}
    for view, values in want.items():
        assert np.abs(np.array(got[view]) - values).max() <= 2, (view, got)
