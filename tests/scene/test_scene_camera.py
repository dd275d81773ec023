import math

import numpy as np
import pytest

from benzin.scene import OrthographicCamera, PerspectiveCamera, from_gltf
from benzin.scene.model import CameraDef


def depth_of(cam, z):
    h = cam.clip_from_view @ np.array([0.0, 0.0, z, 1.0])
    return h[2] / h[3]


def test_perspective_finite_reversed_z_closed_form():
    n, f = 0.1, 100.0
    cam = PerspectiveCamera(math.radians(60), 2.0, n, f)
    c = 1 / math.tan(math.radians(30))
    expected = np.array([[c / 2, 0, 0, 0], [0, c, 0, 0], [0, 0, n / (f - n), n * f / (f - n)], [0, 0, -1, 0]])
    assert np.allclose(cam.clip_from_view, expected)
    assert depth_of(cam, -n) == pytest.approx(1.0)
    assert depth_of(cam, -f) == pytest.approx(0.0, abs=1e-12)
    for z in (-0.5, -3.0, -50.0):
        assert depth_of(cam, z) == pytest.approx(n * (f + z) / ((f - n) * -z))
    assert np.allclose(cam.view_from_clip @ cam.clip_from_view, np.eye(4))


def test_perspective_infinite_far():
    n = 0.05
    cam = PerspectiveCamera(math.radians(45), 1.0, n, None)
    assert depth_of(cam, -n) == pytest.approx(1.0)
    for z in (1.0, 10.0, 1e6):
        assert depth_of(cam, -z) == pytest.approx(n / z)
    assert depth_of(cam, -1e300) == pytest.approx(0.0, abs=1e-200)
    assert np.all(np.isfinite(cam.view_from_clip))


def test_orthographic_reversed_z():
    cam = OrthographicCamera(2.0, 1.0, 0.5, 10.0)
    assert depth_of(cam, -0.5) == pytest.approx(1.0)
    assert depth_of(cam, -10.0) == pytest.approx(0.0)
    assert (cam.clip_from_view @ [2, 1, -3, 1])[:2] == pytest.approx([1, 1])


def test_look_at_view_matrices():
    cam = PerspectiveCamera()
    cam.look_at((0, 0, 5), (0, 0, 0))
    assert np.allclose(cam.position, (0, 0, 5))
    assert np.allclose(cam.forward, (0, 0, -1))
    assert np.allclose(cam.view_from_world @ [0, 0, 0, 1], (0, 0, -5, 1))
    cam.look_at((0, 3, 0), (0, 0, 0))  # looking straight down: up is replaced, no NaN
    assert np.all(np.isfinite(cam.view_from_world))
    assert np.allclose(cam.clip_from_world, cam.clip_from_view @ cam.view_from_world)
    assert np.allclose(cam.world_from_clip @ cam.clip_from_world, np.eye(4))


@pytest.mark.parametrize("aspect", [0.5, 1.0, 2.5])
@pytest.mark.parametrize("direction", [(-1, -1, -1), (0, 0, -1), (1, -0.2, 0.3)])
def test_frame_bounds_keeps_corners_inside(aspect, direction):
    lo, hi = np.array([-1.0, 0.0, -3.0]), np.array([4.0, 2.0, 1.0])
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    for cam in (PerspectiveCamera(math.radians(50), aspect, 0.1, 1000.0), OrthographicCamera(aspect, 1.0, 0.1, 1.0)):
        cam.frame_bounds(lo, hi, direction=direction)
        ndc = cam.project(corners)
        assert np.all(np.abs(ndc[:, :2]) <= 1.0 + 1e-9), ndc
        assert np.all((ndc[:, 2] >= 0) & (ndc[:, 2] <= 1)), ndc
        assert np.abs(ndc[:, :2]).max() > 0.8  # and it is a tight fit, not a far-away dot


def test_from_gltf():
    world = np.eye(4)
    world[:3, 3] = (1, 2, 3)
    world[:3, :3] *= 2.0  # scale is stripped
    cam = from_gltf(CameraDef(type="perspective", yfov=0.7, aspect=None, znear=0.1, zfar=None), world, aspect=1.5)
    assert isinstance(cam, PerspectiveCamera) and cam.aspect == 1.5 and cam.zfar is None
    assert np.allclose(cam.position, (1, 2, 3)) and np.allclose(cam.forward, (0, 0, -1))
    o = PerspectiveCamera.from_gltf(CameraDef(type="orthographic", xmag=3, ymag=2, znear=0.0, zfar=50), np.eye(4), 1.0)
    assert isinstance(o, OrthographicCamera) and o.xmag == 3
