"""EXT_mesh_gpu_instancing under a Pose: a node's placements are one (N, 4, 4) array (MeshInstance.worlds),
and a posed, morphed node draws each placement as its posed node matrix times the placement's offset from
the node, sharing one deformed copy per winding. Checked against the same placements given as separate
MeshInstances (one per placement, the representation the per-draw path was written for): the images
must agree to 1/255 and the posed bounds exactly."""

import warnings

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings, Sun
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World, load_model
from benzin.scene.model import MeshInstance
from benzin.scene.pose import Pose
from benzin.scene.pose_bounds import posed_bounds

pytestmark = pytest.mark.gpu


def _placements():
    out = []
    for x, flip in ((-1.6, 1.0), (0.1, -1.0), (1.4, 1.0)):  # the middle one mirrored: its own winding
        m = np.diag([flip, 1.0, 1.0, 1.0])
        m[:3, 3] = (x, -0.4, 0.0)
        out.append(m)
    return np.stack(out)


def _model(path, as_array: bool):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = load_model(path)
    node = model.nodes[0].world
    mats = node @ _placements()
    if as_array:
        model.instances = [MeshInstance(mesh=0, world=node, node=0, worlds=mats)]
    else:
        model.instances = [MeshInstance(mesh=0, world=m, node=0) for m in mats]
    return model


def _posed(model):
    pose = Pose(model)
    pose.translation[0] = (0.0, 0.3, 0.0)  # the node moves: every placement follows it
    pose.rotation[0] = (0.0, 0.0, np.sin(0.2), np.cos(0.2))
    pose.weights[0, :2] = (0.7, 0.4)
    pose.update()
    world = World()
    world.create_entity(Transform(), ModelInstance(model), pose)
    return world, pose


def test_posed_instance_array_draws_as_separate_instances(rigs, builder, tmp_path):
    deltas = [[[0, 0, 0.5], [0, 0, 0], [0, 0, 0], [0, 0, 0]], [[0, 0, 0], [0.3, 0.2, 0], [0, 0, 0], [0, 0, 0]]]
    path = rigs.morph_square(builder, deltas).write(tmp_path / "morph.gltf")
    cam = OrthographicCamera(2.5, 1.5, 0.05, 20.0)
    cam.look_at((0.0, 0.3, 5.0), (0.0, 0.3, 0.0))
    s = RenderSettings(tonemap="none", ambient=0.0, background=(0.0, 0.0, 0.0),
                       sun=Sun(direction=(0.0, 0.0, -1.0), intensity=2.0))
    images, boxes, scenes = [], [], []
    r = Renderer(None, (64, 40), s, timers=False)
    for as_array in (True, False):
        model = _model(path, as_array)
        world, pose = _posed(model)
        images.append(r.render(world, cam).read()[..., :3].astype(int))
        boxes.append(posed_bounds(pose))
        scenes.append((r.scene.draw_count, len(r.scene.deformer.copies), sorted(b.mirrored for b in r.scene.batches)))
    r.close()
    # one MeshInstance, three draws, one deformed copy per winding (separate instances: one copy each)
    assert scenes[0] == (3, 2, [False, True]) and scenes[1] == (3, 3, [False, False, True]), scenes
    lit = images[1].max(axis=2) > 20
    assert lit.sum() > 200, "the three squares are on screen"
    assert np.abs(images[0] - images[1]).max() <= 1
    assert np.allclose(boxes[0][0], boxes[1][0], atol=1e-12) and np.allclose(boxes[0][1], boxes[1][1], atol=1e-12)
