"""Camera generators and the OpenCV / glTF conventions of cameras.json (numpy only, no GPU).

The renderer-side check of the intrinsics (rasterised edges land where K says) is in
test_batch_render.py.
"""

import math

import numpy as np
import pytest

from benzin.batch.cameras import bounding_sphere, fit_distance, make_cameras, uniforms
from benzin.batch.conventions import FLIP, intrinsics, opencv_extrinsics, project, record
from benzin.batch.job import CameraSpec
from benzin.scene import PerspectiveCamera, cube
from benzin.scene.primitives import model_from_primitives


def _model(scale=(1.0, 0.5, 2.0), offset=(3.0, -1.0, 0.5)):
    prim = cube(0.5)
    prim.positions = (prim.positions * np.float32(scale) + np.float32(offset)).astype(np.float32)
    return model_from_primitives([prim])


def _pixels_from_clip(camera, size, points):
    """Pixel centres from the camera's own clip transform: the rasteriser's mapping, written out."""
    w, h = size
    ndc = camera.project(points)
    return np.c_[(ndc[:, 0] + 1) * w / 2 - 0.5, (1 - ndc[:, 1]) * h / 2 - 0.5]


@pytest.mark.parametrize("size, yfov", [((64, 48), 45.0), ((33, 100), 70.0), ((1920, 1080), 20.0)])
def test_opencv_projection_matches_the_renderers_clip_transform(size, yfov):
    rng = np.random.default_rng(3)
    cam = PerspectiveCamera(yfov=math.radians(yfov), aspect=size[0] / size[1], znear=0.01)
    cam.look_at(eye=(1.0, 2.0, 5.0), target=(0.2, -0.3, 0.1), up=(0.1, 1.0, 0.0))
    K = intrinsics(cam, size)
    R, t = opencv_extrinsics(cam)
    pts = cam.position + (cam.forward * 3 + rng.normal(size=(200, 3)))
    ours = project(K, R, t, pts)
    assert np.all(ours[:, 2] > 0)  # in front: OpenCV z forward
    np.testing.assert_allclose(ours[:, :2], _pixels_from_clip(cam, size, pts), rtol=0, atol=1e-9 * max(size))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert K[0, 2] == pytest.approx((size[0] - 1) / 2) and K[1, 2] == pytest.approx((size[1] - 1) / 2)


def test_record_holds_both_conventions_consistently():
    cam = PerspectiveCamera(yfov=math.radians(50), aspect=2.0, znear=0.1)
    cam.look_at((3, 1, 2), (0, 0, 0))
    rec = record(cam, (128, 64))
    gltf = np.asarray(rec["gltf"]["matrix"]).reshape(4, 4).T  # column-major, as a glTF node's matrix
    np.testing.assert_allclose(gltf, cam.world_from_view, atol=1e-15)
    cv = np.asarray(rec["opencv"]["world_from_camera"])
    np.testing.assert_allclose(cv[:3, :3], gltf[:3, :3] @ FLIP, atol=1e-12)  # same centre, y and z flipped
    np.testing.assert_allclose(cv[:3, 3], cam.position, atol=1e-12)
    R, t = np.asarray(rec["opencv"]["R"]), np.asarray(rec["opencv"]["t"])
    np.testing.assert_allclose(R @ cam.position + t, 0, atol=1e-12)
    assert rec["gltf"]["camera"]["perspective"]["yfov"] == pytest.approx(math.radians(50))
    assert rec["fov_deg"]["y"] == pytest.approx(50) and "zfar" not in rec["gltf"]["camera"]["perspective"]


def test_orbit_views_frame_the_model():
    model = _model()
    spec = CameraSpec(type="orbit", views=6, elevations_deg=(0.0, 45.0), distance=(1.0, 1.0), yfov_deg=40)
    size = (80, 60)
    cams = make_cameras(spec, "m", model, size)
    assert len(cams) == 12
    center, radius = bounding_sphere(model)
    d0 = fit_distance(radius, math.radians(40), 80 / 60)
    lo, hi = model.bounds()
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    for i, (cam, info) in enumerate(cams):
        assert np.linalg.norm(cam.position - center) == pytest.approx(d0)
        np.testing.assert_allclose(cam.forward, (center - cam.position) / d0, atol=1e-12)
        px = project(intrinsics(cam, size), *opencv_extrinsics(cam), corners)
        assert np.all((px[:, 0] > -0.5) & (px[:, 0] < size[0] - 0.5) & (px[:, 1] > -0.5) & (px[:, 1] < size[1] - 0.5))
        assert info["elevation_deg"] == (0.0 if i < 6 else 45.0)
        assert info["azimuth_deg"] == pytest.approx(60.0 * (i % 6))
    front = cams[0][0].position - center
    assert front[2] == pytest.approx(d0)  # azimuth 0 = on +Z, the glTF front
    assert cams[1][0].position[0] > center[0]  # azimuth grows towards +X


def test_random_views_are_seeded_per_model_and_stay_in_range():
    model = _model()
    spec = CameraSpec(type="random", count=64, seed=7, hemisphere=True, distance=(1.2, 2.0))
    size = (32, 32)
    a = make_cameras(spec, "chair", model, size, job_seed=1)
    b = make_cameras(spec, "chair", model, size, job_seed=1)
    c = make_cameras(spec, "table", model, size, job_seed=1)
    pa = np.array([cam.position for cam, _ in a])
    assert np.array_equal(pa, np.array([cam.position for cam, _ in b]))
    assert not np.allclose(pa, np.array([cam.position for cam, _ in c]))
    center, radius = bounding_sphere(model)
    d = np.linalg.norm(pa - center, axis=1) / fit_distance(radius, math.radians(45), 1.0)
    assert d.min() >= 1.2 - 1e-12 and d.max() <= 2.0 + 1e-12 and d.max() - d.min() > 0.5
    assert np.all(pa[:, 1] >= center[1] - 1e-12)  # the +Y hemisphere
    # the raw PCG64 stream (stable across NumPy versions by NEP 19): a fixed seed gives fixed values
    np.testing.assert_allclose(uniforms([1, 2, 3], 2), uniforms([1, 2, 3], 2))
    u = uniforms([0], 100000)
    assert 0 <= u.min() and u.max() < 1 and abs(u.mean() - 0.5) < 0.005


def test_list_and_file_cameras(tmp_path):
    model = _model()
    spec = CameraSpec(type="list", cameras=({"eye": [0, 0, 9], "target": [0, 0, 0], "yfov_deg": 30},))
    [(cam, info)] = make_cameras(spec, "m", model, (64, 64))
    np.testing.assert_allclose(cam.position, (0, 0, 9)) and info == {"generator": "list", "index": 0}
    assert cam.yfov == pytest.approx(math.radians(30))
    from benzin.errors import AssetError

    with pytest.raises(AssetError, match="has no cameras"):
        make_cameras(CameraSpec(type="file"), "m", model, (64, 64))
    from benzin.scene import load_model

    [(cam, info)] = make_cameras(CameraSpec(type="file"), "m", load_model(_gltf_with_camera(tmp_path)), (64, 32))
    np.testing.assert_allclose(cam.position, (0.0, 0.5, 5.0), atol=1e-6)
    assert cam.yfov == pytest.approx(0.6) and cam.aspect == 2.0  # the image's aspect, not the file's 1.0
    assert info["name"] == "shot" and info["generator"] == "file"


def _gltf_with_camera(folder):
    """A triangle and a camera node at (0, 0.5, 5) looking down -Z, as a .gltf with an embedded buffer."""
    import base64
    import json

    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
           "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0.5, 5]}],
           "cameras": [{"name": "shot", "type": "perspective",
                        "perspective": {"yfov": 0.6, "aspectRatio": 1.0, "znear": 0.1}}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1, 1, 0]}],
           "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
           "buffers": [{"byteLength": len(pos),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(pos).decode()}]}
    path = folder / "cam.gltf"
    path.write_text(json.dumps(doc))
    return path
