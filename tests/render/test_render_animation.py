"""Node animation reaches the screen: a model whose child node is moved and turned by a glTF-style
animation, posed by ``Animator.set_time``, renders the same image (±1/255) as the static cube placed by
an entity Transform at the analytic pose -- and differs from the rest pose, so the test can fail.
Then the animation plays on in the same renderer (the draw records follow the Pose's version)."""

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings, Sun
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.animation import Animator
from benzin.scene.animation_data import Animation, Channel, KeyframeSampler
from benzin.scene.model import Material, Mesh, MeshInstance, Model, Node
from benzin.scene.primitives import cube

ANGLE = np.pi / 3  # about +Y at t = 1.0 (LINEAR from 0 at t = 0 to 2*ANGLE at t = 2)
SHIFT = np.array([0.4, 0.2, 0.0])  # translation at t = 1.0


def _mesh():
    prim = cube(0.8)
    prim.material = 0
    mat = Material(base_color_factor=(0.7, 0.4, 0.2, 1.0), metallic_factor=0.0, roughness_factor=0.5)
    return Mesh("box", [prim]), mat


def animated_model():
    mesh, mat = _mesh()
    eye = np.eye(4)
    ident = np.array([0.0, 0.0, 0.0, 1.0])
    nodes = [Node("root", -1, eye, eye, trs=(np.zeros(3), ident, np.ones(3))),
             Node("box", 0, eye, eye, mesh=0, trs=(np.zeros(3), ident, np.ones(3)))]
    times = np.array([0.0, 2.0])
    q = np.array([[0, 0, 0, 1.0], [0, np.sin(ANGLE), 0, np.cos(ANGLE)]])
    anim = Animation("move", samplers=[KeyframeSampler(times, np.array([[0, 0, 0], 2 * SHIFT]), "LINEAR"),
                                       KeyframeSampler(times, q, "LINEAR")],
                     channels=[Channel(0, "translation", node=1), Channel(1, "rotation", node=1)])
    return Model(path="<animated box>", meshes=[mesh], materials=[mat], nodes=nodes,
                 instances=[MeshInstance(0, eye, node=1)], animations=[anim])


def shoot(world, renderer):
    cam = OrthographicCamera(1.2, 1.2, 0.05, 20.0)
    cam.look_at((1.5, 2.0, 4.0), (0.0, 0.0, 0.0))
    return renderer.render(world, cam).read()[..., :3].astype(int)


@pytest.mark.gpu
def test_node_animation_renders_the_posed_node():
    s = RenderSettings(tonemap="none", ambient=0.05, background=(0.0, 0.0, 0.0),
                       sun=Sun(direction=(-0.3, -1.0, -0.5), intensity=2.5))
    r = Renderer(None, (48, 48), s, timers=False)
    world = World()
    e = world.create_entity(Transform(translation=np.array([-0.2, 0.0, 0.0])), ModelInstance(animated_model()))
    rest = shoot(world, r)
    anim = Animator(world, e, "move").set_time(1.0)
    posed = shoot(world, r)

    mesh, mat = _mesh()
    static = Model(path="<static box>", meshes=[mesh], materials=[mat], instances=[MeshInstance(0, np.eye(4))])
    expect_world = World()
    expect_world.create_entity(Transform(translation=SHIFT + [-0.2, 0.0, 0.0],
                                         rotation=np.array([0, np.sin(ANGLE / 2), 0, np.cos(ANGLE / 2)])),
                               ModelInstance(static))
    expected = shoot(expect_world, Renderer(None, (48, 48), s, timers=False))
    assert np.abs(posed - expected).max() <= 1
    assert np.abs(posed - rest).max() > 40 and (posed.sum(-1) > 0).sum() > 100

    anim.play(speed=1.0, loop=False)
    anim.update(1.0)  # t = 2: twice the angle and the shift
    later = shoot(world, r)
    assert np.abs(later - posed).max() > 40
