"""Orthographic cameras: the view direction is the same for every pixel (parallel rays), so a flat,
uniformly lit metal plane must come out as one colour. A renderer that took V from the eye position
(the perspective formula) would shade a gradient across it. Bound: max - min <= 1/255 over the plane,
in both lighting paths and both geometry paths."""

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings, Sun
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Material, Mesh, MeshInstance, Model
from benzin.scene.primitives import quad


@pytest.mark.gpu
@pytest.mark.parametrize("lighting,geometry",
                         [("compute", "raster"), ("fragment", "raster"), ("compute", "visibility")])
def test_flat_plane_is_uniform_under_orthographic_view(lighting, geometry):
    prim = quad(4.0, plane="xy")
    prim.material = 0
    model = Model(path="plane", meshes=[Mesh("p", [prim])], instances=[MeshInstance(0, np.eye(4))],
                  materials=[Material(base_color_factor=(0.9, 0.6, 0.3, 1.0), metallic_factor=1.0,
                                      roughness_factor=0.35)])
    world = World()
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.05, 20.0)
    cam.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0))
    s = RenderSettings(lighting=lighting, geometry=geometry, tonemap="none", ambient=0.0,
                       sun=Sun(direction=(0.3, 0.2, -1.0), intensity=3.0))
    img = Renderer(None, (64, 64), s, timers=False).render(world, cam).read()[..., :3].astype(int)
    assert img.mean() > 20, "the plane must be lit"
    assert (img.max(axis=(0, 1)) - img.min(axis=(0, 1))).max() <= 1
