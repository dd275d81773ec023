import math

import numpy as np
import pytest

from benzin.errors import ConfigError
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


def _look_at_reference(eye, target, up):
    """look_at's frame from float64 numpy (the construction look_at computes with Python floats)."""
    eye, f, up = (np.asarray(x, np.float64) for x in (eye, np.subtract(target, eye), up))
    f = f / np.linalg.norm(f)
    up = up / np.linalg.norm(up)
    if abs(f @ up) > 1 - 1e-9:
        up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    r = np.cross(f, up)
    r = r / np.linalg.norm(r)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = r, np.cross(r, f), -f, eye
    return m


def test_look_at_matches_a_float64_reference():
    """Random placements (huge and tiny offsets, up along the view, numpy and int inputs): the same frame as
    numpy's float64 construction to a few ulps, orthonormal, and bad input still refused."""
    rng = np.random.default_rng(7)
    cam = PerspectiveCamera()
    cases = [((0, 3, 0), (0, 0, 0), (0, 1, 0)), ((1e15, -2e15, 3e15), (1e15 + 1.0, -2e15, 3e15), (0, 1, 0)),
             ((1e-9, 0, 0), (0, 2e-9, 0), (0, 0, 1)), (np.array([1.0, 2.0, 3.0]), (4, 5, 6), np.array([0, 0, 2]))]
    cases += [(tuple(rng.normal(size=3) * 10), tuple(rng.normal(size=3)), tuple(rng.normal(size=3)))
              for _ in range(50)]
    for eye, target, up in cases:
        cam.look_at(eye, target, up)
        ref = _look_at_reference(eye, target, up)
        scale = max(1.0, float(np.abs(ref[:3, 3]).max()))
        assert np.allclose(cam.world_from_view[:3, :3], ref[:3, :3], rtol=0, atol=1e-12), (eye, target, up)
        assert np.allclose(cam.world_from_view[:3, 3], ref[:3, 3], rtol=0, atol=1e-15 * scale)
        rot = cam.world_from_view[:3, :3]
        assert np.allclose(rot.T @ rot, np.eye(3), atol=1e-12) and np.linalg.det(rot) == pytest.approx(1.0)
    for bad in ((float("nan"), 0, 0), (True, 0, 0), "abc", (0, 0)):
        with pytest.raises(ConfigError, match="look_at eye"):
            cam.look_at(bad, (0, 0, 0))
