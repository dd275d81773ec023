"""Facing rules of glTF: single-sided materials are culled from behind; double-sided ones are drawn
from behind with the normal flipped (so they light like their front); a mirroring transform (negative
determinant) flips the winding, which must not make a single-sided surface disappear.

A quad (normal +Z) under a sun shining along the view: seen from the front, from behind when
double-sided, and mirrored by scale (-1, 1, 1) - all three must have the same colour (±1/255); from
behind while single-sided it must be gone (background). In both geometry paths.
"""

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings, Sun
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Material, Mesh, MeshInstance, Model
from benzin.scene.primitives import quad


def shot(geometry, eye, double_sided=False, scale=(1.0, 1.0, 1.0)):
    prim = quad(1.5, plane="xy")
    prim.material = 0
    mat = Material(base_color_factor=(0.2, 0.7, 0.4, 1.0), metallic_factor=0.0, roughness_factor=0.6,
                   double_sided=double_sided)
    model = Model(path="quad", meshes=[Mesh("q", [prim])], materials=[mat], instances=[MeshInstance(0, np.eye(4))])
    world = World()
    world.create_entity(Transform(scale=np.array(scale)), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.05, 20.0)
    cam.look_at(eye, (0.0, 0.0, 0.0))
    direction = -np.asarray(eye, float)  # the sun travels along the view: the visible side is lit head-on
    s = RenderSettings(geometry=geometry, tonemap="none", ambient=0.0, background=(0.0, 0.0, 0.0),
                       sun=Sun(direction=tuple(direction), intensity=2.0))
    img = Renderer(None, (32, 32), s, timers=False).render(world, cam).read()[..., :3].astype(int)
    return img[16, 16], img


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_facing_rules(geometry):
    front, _ = shot(geometry, (0.0, 0.0, 5.0))
    back_double, _ = shot(geometry, (0.0, 0.0, -5.0), double_sided=True)
    back_single, img = shot(geometry, (0.0, 0.0, -5.0))
    mirrored, _ = shot(geometry, (0.0, 0.0, 5.0), scale=(-1.0, 1.0, 1.0))
    assert front.max() > 40, "the front must be lit"
    assert np.abs(back_double - front).max() <= 1, (front, back_double)
    assert np.abs(mirrored - front).max() <= 1, (front, mirrored)
    assert img.max() == 0, "a single-sided quad seen from behind is culled"


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_instance_arrays_split_by_winding(geometry):
    """EXT_mesh_gpu_instancing placements are one (N, 4, 4) array: plain and mirrored instances of
    one MeshInstance must land in batches of their own winding, and both stay visible and equal."""
    prim = quad(0.8, plane="xy")
    prim.material = 0
    mat = Material(base_color_factor=(0.2, 0.7, 0.4, 1.0), metallic_factor=0.0, roughness_factor=0.6)
    left, right = np.eye(4), np.diag([-1.0, 1.0, 1.0, 1.0])
    left[0, 3], right[0, 3] = -0.5, 0.5
    model = Model(path="quads", meshes=[Mesh("q", [prim])], materials=[mat],
                  instances=[MeshInstance(0, np.eye(4), worlds=np.stack([left, right]))])
    world = World()
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.05, 20.0)
    cam.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0))
    s = RenderSettings(geometry=geometry, tonemap="none", ambient=0.0, background=(0.0, 0.0, 0.0),
                       sun=Sun(direction=(0.0, 0.0, -1.0), intensity=2.0))
    r = Renderer(None, (32, 32), s, timers=False)
    img = r.render(world, cam).read()[..., :3].astype(int)
    assert sorted(b.mirrored for b in r.scene.batches) == [False, True] and r.scene.draw_count == 2
    a, b = img[16, 8], img[16, 24]
    assert a.max() > 40 and np.abs(a - b).max() <= 1, (a, b)
    r.close()
