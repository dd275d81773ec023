"""Cameras in computer-vision conventions: intrinsics K (off-centre principal point), OpenCV and OpenGL
extrinsics, camera.json. References are float64 K [R | t] projections written out here."""

import json
import math

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.scene import OrthographicCamera, PerspectiveCamera
from benzin.scene.camera import camera_from_dict
from benzin.scene.camera_cv import (
    OPENCV_FROM_OPENGL, ndc_from_pixels, opencv_pose_from_opengl, opengl_pose_from_opencv,
    pixels_from_ndc,
)
from benzin.scene.mathutil import quat_to_matrix

W, H = 640, 360
K = np.array([[500.0, 0.0, 300.25], [0.0, 480.0, 190.5], [0.0, 0.0, 1.0]])  # fx != fy, off-centre


def random_pose(seed):
    rng = np.random.default_rng(seed)
    R = quat_to_matrix(rng.normal(size=4))
    t = rng.normal(size=3) * 3
    return R, t


def points_in_front(R, t, n=200, seed=0):
    """World points whose OpenCV camera-space z is in [0.5, 50] and that land roughly in the image."""
    rng = np.random.default_rng(seed)
    z = rng.uniform(0.5, 50, n)
    u, v = rng.uniform(-50, W + 50, n), rng.uniform(-50, H + 50, n)
    cam = np.stack([(u - K[0, 2]) / K[0, 0] * z, (v - K[1, 2]) / K[1, 1] * z, z], 1)
    return (cam - t) @ R  # x_world = R^T (x_cam - t)


def reference_pixels(K, R, t, X):
    """float64 K [R | t] X, dehomogenised: the OpenCV pinhole model."""
    h = (X @ R.T + t) @ K.T
    return h[:, :2] / h[:, 2:3], h[:, 2]


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_clip_from_world_agrees_with_k_r_t(seed):
    R, t = random_pose(seed)
    X = points_in_front(R, t, seed=seed)
    cam = PerspectiveCamera.from_opencv(K, R, t, W, H, znear=0.1)
    ref, z = reference_pixels(K, R, t, X)
    # through the matrices the renderer uploads: clip = clip_from_world @ X, NDC -> pixels
    clip = np.c_[X, np.ones(len(X))] @ cam.clip_from_world.T
    ndc = clip[:, :3] / clip[:, 3:4]
    uv = np.stack([(ndc[:, 0] + 1) * W / 2 - 0.5, (1 - ndc[:, 1]) * H / 2 - 0.5], 1)
    rel = np.abs(uv - ref).max() / np.abs(ref).max()
    assert rel < 1e-9, rel
    assert np.abs(cam.project_pixels(X, W, H) - ref).max() / np.abs(ref).max() < 1e-9
    # reversed-Z with the infinite far plane is kept: NDC depth = znear / z, 1 at the near plane
    assert np.allclose(ndc[:, 2], 0.1 / z, rtol=1e-9, atol=0)
    assert cam.zfar is None and np.array_equal(cam.clip_from_view[2], [0, 0, 0, 0.1])
    assert np.array_equal(cam.clip_from_view[3], [0, 0, -1, 0])


def test_optical_axis_lands_on_the_principal_point():
    cam = PerspectiveCamera.from_intrinsics(K, W, H)
    on_axis = np.array([[0.0, 0.0, -7.0]])  # OpenGL view space = world here: straight ahead
    assert np.allclose(cam.project_pixels(on_axis, W, H), [[K[0, 2], K[1, 2]]], rtol=0, atol=1e-9)
    # one pixel right of the axis at depth z is x = z / fx in OpenCV camera space
    assert np.allclose(cam.project_pixels([[7.0 / K[0, 0], 7.0 / K[1, 1], -7.0]], W, H), [[K[0, 2] + 1, K[1, 2] - 1]])


def test_centred_camera_has_the_expected_intrinsics():
    cam = PerspectiveCamera(math.radians(90), 1.0)
    assert np.allclose(cam.intrinsics(100, 100), [[50, 0, 49.5], [0, 50, 49.5], [0, 0, 1]], rtol=0, atol=1e-12)
    cam = PerspectiveCamera(math.radians(50), W / H)
    k = cam.intrinsics(W, H)
    assert k[0, 0] == pytest.approx(k[1, 1], rel=1e-14) and (k[0, 2], k[1, 2]) == ((W - 1) / 2, (H - 1) / 2)
    assert k[1, 1] == pytest.approx(H / 2 / math.tan(math.radians(25)), rel=1e-14)


def test_pixel_convention_matches_the_framebuffer():
    # pixel i's centre is at framebuffer x = i + 0.5, i.e. NDC (i + 0.5) / W * 2 - 1 (the renderer's pixel grid)
    i = np.arange(W)
    ndc = ndc_from_pixels(np.c_[i, np.zeros(W)], W, H)
    assert np.allclose(ndc[:, 0], (i + 0.5) / W * 2 - 1, rtol=0, atol=1e-15)
    assert ndc[0, 1] == pytest.approx(1 - 1 / H)  # row 0 is the top
    uv = np.random.default_rng(0).uniform(-10, 700, (50, 2))
    assert np.allclose(pixels_from_ndc(ndc_from_pixels(uv, W, H), W, H), uv, rtol=0, atol=1e-12)


def test_round_trips():
    cam = PerspectiveCamera.from_intrinsics(K, W, H)
    np.testing.assert_allclose(cam.intrinsics(W, H), K, rtol=1e-14, atol=0)
    c2 = PerspectiveCamera.from_intrinsics(cam.intrinsics(W, H), W, H)
    assert c2.yfov == pytest.approx(cam.yfov, rel=1e-15) and c2.aspect == pytest.approx(cam.aspect, rel=1e-15)
    np.testing.assert_allclose(c2.principal_point_ndc, cam.principal_point_ndc, rtol=1e-14, atol=1e-16)
    R, t = random_pose(7)
    cam.set_opencv_extrinsics(R, t)
    R2, t2 = cam.opencv_extrinsics()
    assert np.array_equal(R2, R)  # transposes and sign flips only: bit-exact
    np.testing.assert_allclose(t2, t, rtol=1e-14, atol=1e-15)
    cv = cam.world_from_camera_opencv
    assert np.array_equal(opengl_pose_from_opencv(cv), cam.world_from_view)
    assert np.array_equal(opencv_pose_from_opengl(cam.world_from_view), cv)
    assert np.allclose(cam.camera_from_world_opencv[:3], np.c_[R, t], rtol=0, atol=1e-14)
    cam.camera_from_world_opencv = np.r_[np.c_[R2, t2], [[0, 0, 0, 1]]]
    np.testing.assert_allclose(cam.world_from_camera_opencv, cv, rtol=0, atol=1e-14)


def test_axis_conventions():
    cam = PerspectiveCamera()
    cam.look_at((0, 0, 5), (0, 0, 0))
    R, t = cam.opencv_extrinsics()
    # OpenCV: the target is straight ahead (+z), world +Y (up) is image -y (up on screen = v decreasing)
    assert np.allclose(R @ (0, 0, 0) + t, (0, 0, 5))
    assert np.allclose(R @ (0, 1, 0), (0, -1, 0)) and np.allclose(R @ (1, 0, 0), (1, 0, 0))
    assert np.array_equal(OPENCV_FROM_OPENGL @ OPENCV_FROM_OPENGL, np.eye(4))


def test_to_dict_is_json_and_rebuilds_the_camera_exactly():
    R, t = random_pose(4)
    cam = PerspectiveCamera.from_opencv(K, R, t, W, H, znear=0.2, zfar=80.0)
    d = json.loads(json.dumps(cam.to_dict(W, H)))
    assert d["type"] == "perspective" and (d["width"], d["height"]) == (W, H) and d["zfar"] == 80.0
    np.testing.assert_allclose(d["intrinsics"]["K"], K, rtol=1e-14)
    assert d["intrinsics"]["skew"] == 0 and "pixel centres" in d["intrinsics"]["pixels"]
    assert np.array_equal(d["opencv"]["R"], R) and np.allclose(d["opencv"]["t"], t, rtol=1e-14)
    ocv, ogl = d["opencv"], d["opengl"]
    assert np.allclose(np.array(ocv["camera_from_world"]) @ np.array(ocv["world_from_camera"]), np.eye(4))
    assert np.array_equal(np.array(ogl["world_from_camera"]) @ OPENCV_FROM_OPENGL, ocv["world_from_camera"])
    back = camera_from_dict(d)
    assert np.array_equal(back.clip_from_world, cam.clip_from_world)
    assert np.array_equal(back.clip_from_view, cam.clip_from_view)
    ortho = OrthographicCamera(2.0, 1.0, 0.1, 30.0)
    ortho.look_at((1, 2, 3), (0, 0, 0))
    d = json.loads(json.dumps(ortho.to_dict(64, 32)))
    assert d["type"] == "orthographic" and "intrinsics" not in d and d["xmag"] == 2.0
    assert np.array_equal(camera_from_dict(d).clip_from_world, ortho.clip_from_world)
    inf = json.loads(json.dumps(PerspectiveCamera(1.0, 1.0, 0.1, None).to_dict(8, 8)))
    assert inf["zfar"] is None and camera_from_dict(inf).zfar is None


def test_frame_bounds_with_an_off_centre_principal_point():
    cam = PerspectiveCamera.from_intrinsics(K, W, H)
    lo, hi = np.array([-1.0, -2.0, -0.5]), np.array([3.0, 1.0, 0.5])
    cam.frame_bounds(lo, hi, direction=(0.3, -0.2, -1.0), margin=1.0)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    uv = cam.project_pixels(corners, W, H)
    assert np.all(uv >= -0.5 - 1e-6) and np.all(uv[:, 0] <= W - 0.5 + 1e-6) and np.all(uv[:, 1] <= H - 0.5 + 1e-6)
    # tight: some corner touches an image edge (the nearest distance that shows the whole box)
    edge = np.min(np.abs(np.c_[uv + 0.5, uv[:, :1] - (W - 0.5), uv[:, 1:] - (H - 0.5)]))
    assert edge < 1e-6


@pytest.mark.parametrize("call, fragment", [
    (lambda: PerspectiveCamera.from_intrinsics([[500, 2, 320], [0, 500, 180], [0, 0, 1]], W, H), "skew"),
    (lambda: PerspectiveCamera.from_intrinsics([[500, 0, 320], [0, -500, 180], [0, 0, 1]], W, H), "positive"),
    (lambda: PerspectiveCamera.from_intrinsics([[500, 0, 320], [0, 500, 180]], W, H), "shape"),
    (lambda: PerspectiveCamera.from_intrinsics([[500, 0, 320], [0, 500, 180], [0, 1, 1]], W, H), "K: expected"),
    (lambda: PerspectiveCamera.from_intrinsics([[np.nan, 0, 320], [0, 500, 180], [0, 0, 1]], W, H), "NaN"),
    (lambda: PerspectiveCamera.from_intrinsics(K, 0, H), "width"),
    (lambda: PerspectiveCamera.from_intrinsics(K, W, 2.5), "height"),
    (lambda: PerspectiveCamera().set_opencv_extrinsics(np.diag([1.0, 1.0, -1.0]), [0, 0, 0]), "not a rotation"),
    (lambda: PerspectiveCamera().set_opencv_extrinsics(np.eye(3) * 2, [0, 0, 0]), "not a rotation"),
    (lambda: PerspectiveCamera().set_opencv_extrinsics(np.eye(3), [0, 0]), "t: expected shape"),
])
def test_bad_camera_input_is_a_config_error(call, fragment):
    with pytest.raises(ConfigError, match=fragment):
        call()


def test_scaled_pose_has_no_opencv_extrinsics():
    cam = PerspectiveCamera()
    cam.world_from_view = np.diag([2.0, 2.0, 2.0, 1.0])
    with pytest.raises(ConfigError, match="scale or shear"):
        cam.opencv_extrinsics()
    assert cam.to_dict(4, 4)["opencv"]["R"] is None  # the dict still has the 4x4 poses
