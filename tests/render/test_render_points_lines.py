"""Points and lines are drawn (passes/points_lines.py): sizes in pixels, unlit without normals, depth-tested,
with ids, on every geometry path (raster, visibility, compute).

An orthographic camera with one world unit per pixel puts every quad edge on a pixel boundary, so
the covered pixels are known exactly: a point of size 5 at a pixel centre covers 5 x 5 pixels, a
horizontal segment 3 pixels wide between pixel boundaries x0..x1 covers (x1 - x0) x 3.
"""

import numpy as np
import pytest

from benzin.scene import (DirectionalLight, ModelInstance, OrthographicCamera, Semantic, Transform, World,
                          lines_from_arrays, points_from_arrays, quad)

W, H = 40, 32


def _camera():
    c = OrthographicCamera(xmag=W / 2, ymag=H / 2, znear=0.1, zfar=20.0)
    c.look_at((0.0, 0.0, 10.0), (0.0, 0.0, 0.0))
    return c


def _fb(x, y):
    """World (x, y) of a framebuffer position (x right, y down, pixel centres at +0.5)."""
    return x - W / 2, H / 2 - y


def _world(*models):
    w = World()
    ents = [w.create_entity(Transform(), ModelInstance(m)) for m in models]
    return w, ents


RED, GREEN = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0)


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility", "compute"])
def test_points_and_lines_cover_exact_pixels_with_their_ids(ref, geometry):
    centres = [(6.5, 6.5), (20.5, 10.5), (33.5, 25.5)]
    pts = points_from_arrays(np.array([[*_fb(*c), 0.0] for c in centres]), colors=np.array([GREEN] * 3), size=5.0)
    line = lines_from_arrays(np.array([[*_fb(8.0, 20.5), 0.0], [*_fb(28.0, 20.5), 0.0]]),
                             colors=np.array([RED] * 2), width=3.0)
    world, (e_pts, e_line) = _world(pts, line)
    r = ref.renderer((W, H), keep_gbuffer=False, geometry=geometry)
    r.render(world, _camera(), outputs=("color", "instance", "depth"))
    out = r.read()
    want = np.zeros((H, W), np.uint32)
    for x, y in centres:
        want[int(y) - 2:int(y) + 3, int(x) - 2:int(x) + 3] = e_pts
    want[19:22, 8:28] = e_line
    assert np.array_equal(out["instance"], want)
    # unlit (no normals): the colour is the vertex colour exactly, tonemap "none"
    assert np.all(out["color"][want == e_pts][:, :3] == (0, 255, 0))
    assert np.all(out["color"][want == e_line][:, :3] == (255, 0, 0))
    assert np.allclose(out["depth"][want > 0], 10.0, rtol=1e-6) and np.all(np.isinf(out["depth"][want == 0]))
    assert r.scene.triangles == 0 and len(r.scene.point_line_batches()) == 2
    r.close()


@pytest.mark.gpu
def test_points_are_depth_tested_and_lit_only_with_normals(ref):
    wall = ref.material((0.5, 0.5, 0.5), unlit=True)
    behind = points_from_arrays(np.array([[*_fb(10.5, 10.5), -1.0]]), colors=np.array([RED]), size=3.0)
    front = points_from_arrays(np.array([[*_fb(30.5, 10.5), 1.0]]), colors=np.array([RED]), size=3.0)
    lit = points_from_arrays(np.array([[*_fb(20.5, 24.5), 1.0]]), colors=np.array([GREEN]), size=3.0,
                             normals=np.array([[0.0, 0.0, 1.0]]))
    world = ref.world_of((quad(1000.0, plane="xy"), wall, Transform(translation=np.array([0.0, 0.0, 0.0]))))
    for m in (behind, front, lit):
        world.create_entity(Transform(), ModelInstance(m))
    r = ref.renderer((W, H), keep_gbuffer=False)
    cam = _camera()
    dark = r.render(world, cam).read()
    world.create_entity(DirectionalLight((1.0, 1.0, 1.0), 2.0, (0.0, 0.0, -1.0)))
    bright = r.render(world, cam).read()
    grey = dark[0, 0, :3]
    assert np.all(dark[10, 10, :3] == grey)  # the point behind the wall is hidden
    assert np.all(dark[10, 30, :3] == (255, 0, 0)) and np.all(bright[10, 30, :3] == (255, 0, 0))  # unlit: no change
    assert bright[24, 20, 1] > dark[24, 20, 1]  # with normals: lit by the sun
    r.close()


@pytest.mark.gpu
@pytest.mark.shared
def test_mesh_primitive_modes_shows_all_its_primitives(ref, gltf_samples):
    """The sample's seven meshes (POINTS, LINES, LINE_LOOP, LINE_STRIP, TRIANGLES, STRIP, FAN), one per
    node: labelled per node, every label shows up in the semantic output."""
    from benzin.render.api import auto_camera
    from benzin.scene import load_model

    model = load_model(gltf_samples / "MeshPrimitiveModes" / "glTF" / "MeshPrimitiveModes.gltf")
    w = World()
    w.create_entity(Transform(), ModelInstance(model), Semantic(by="node"))
    r = ref.renderer((160, 120), keep_gbuffer=False)
    r.render(w, auto_camera(w, (160, 120)), outputs=("semantic",))
    seen = set(np.unique(r.read()["semantic"])) - {0}
    assert len(r.record.semantic_names) == 7 and seen == set(r.record.semantic_names), r.record.semantic_names
    r.close()
