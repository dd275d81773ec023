"""Until points and lines have their own pass, a model holding them renders exactly its triangles: a
"lines" or "points" primitive is never drawn as triangles (its index list would make garbage triangles)."""

import numpy as np
import pytest

from benzin.scene import ModelInstance, Transform, World
from benzin.scene.model import Material, Mesh, MeshInstance, Primitive
from benzin.scene.primitives import model_from_primitives, quad


def _world(with_extras: bool):
    floor = quad(2.0, plane="xy", material=0)
    model = model_from_primitives([floor], [Material(base_color_factor=(0.8, 0.5, 0.2, 1.0), unlit=True)])
    if with_extras:
        # a line list and a point list whose indices, read as triangles, would cover the middle of the view
        pos = np.array([[-0.8, -0.8, 0.1], [0.8, -0.8, 0.1], [0.0, 0.8, 0.1], [0.8, 0.8, 0.1]], np.float32)
        lines = Primitive(positions=pos, indices=np.array([0, 1, 2, 3, 1, 2], np.uint32), mode="lines")
        points = Primitive(positions=pos, indices=np.array([0, 1, 2], np.uint32), mode="points", size=8.0)
        model.meshes.append(Mesh(name="extras", primitives=[lines, points]))
        model.instances.append(MeshInstance(mesh=1, world=np.eye(4)))
    w = World()
    w.create_entity(Transform(), ModelInstance(model))
    return w


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_points_and_lines_are_not_drawn_as_triangles(ref, geometry):
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), aspect=1.0)
    r = ref.renderer((32, 32), geometry=geometry)
    plain = r.render(_world(False), cam).read()
    batches = len(r.scene.batches)
    extras = r.render(_world(True), cam).read()
    assert len(r.scene.batches) == batches == 1 and r.scene.triangles == 2
    assert np.array_equal(plain, extras)
    assert plain[..., :3].mean() > 20  # the quad shows (unlit): not two black images compared
    r.close()
