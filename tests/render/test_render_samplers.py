"""glTF sampler wrap modes (repeat, clamp-to-edge, mirrored-repeat) are honoured in both geometry paths.

A quad whose u runs from -1 to 2 across a 96x32 view shows a 4x4 texture (left half red, right half
blue) three times over. Sampled at u = -0.75, -0.25, 0.25, 0.75, 1.25, 1.75 (centres of the sixths),
the albedo debug view (sRGB as authored) must be exactly (±2/255):
  repeat: R B R B R B;  clamp-to-edge: R R R B B B;  mirrored-repeat: B R R B B R.
"""

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Primitive, Sampler, TextureRef

RED, BLUE = (255, 0, 0), (0, 0, 255)
EXPECT = {
    "repeat": [RED, BLUE, RED, BLUE, RED, BLUE],
    "clamp-to-edge": [RED, RED, RED, BLUE, BLUE, BLUE],
    "mirror-repeat": [BLUE, RED, RED, BLUE, BLUE, RED],
}


def quad_model(wrap: str) -> Model:
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    uv = np.array([[-1, 1], [2, 1], [2, 0], [-1, 0]], np.float32)
    prim = Primitive(positions=pos, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)), texcoord0=uv, material=0)
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[:, :2] = (*RED, 255)
    tex[:, 2:] = (*BLUE, 255)
    mat = Material(base_color_texture=TextureRef(image=0, sampler=0), metallic_factor=0.0, roughness_factor=1.0)
    return Model(path=f"quad-{wrap}", meshes=[Mesh("q", [prim])], materials=[mat], images=[Image("t", tex)],
                 samplers=[Sampler(wrap_s=wrap, wrap_t="clamp-to-edge")], instances=[MeshInstance(0, np.eye(4))])


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
@pytest.mark.parametrize("wrap", list(EXPECT))
@pytest.mark.parametrize("mag", ["linear", "nearest"])
def test_wrap_modes(wrap, geometry, mag):
    """Also with magFilter NEAREST (texel loads instead of the trilinear sampler)."""
    world = World()
    model = quad_model(wrap)
    model.samplers[0].mag_filter = mag
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (96, 32), RenderSettings(view="albedo", geometry=geometry), timers=False)
    img = r.render(world, cam).read()[..., :3].astype(int)
    got = [tuple(img[16, 8 + 16 * k]) for k in range(6)]
    for g, want in zip(got, EXPECT[wrap]):
        assert np.abs(np.array(g) - want).max() <= 2, (wrap, geometry, got)
