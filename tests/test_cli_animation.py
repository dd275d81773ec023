"""``benzin render`` of animated files: ``--animation`` / ``--time`` draw the pose, a skinned model deforms,
``--frames`` / ``--fps`` write numbered images or a video, and their mistakes are one error line (exit 2).

Renders are tiny (32x24): the OBJ cube of cli_support.py as a glTF whose node slides along x over 1 s.
"""

import json

import numpy as np
import pytest

from cli_support import CUBE_OBJ, assert_clean_error, run, write_cube


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    return write_cube(tmp_path_factory.mktemp("cli-animation"))


def animated_cube_gltf(path, translation=None):
    """The OBJ cube as a glTF whose node slides from x = 0 to x = 2 over 1 s ("slide"), or, with
    ``translation``, the same cube standing still there (no animation)."""
    import base64

    v = [list(map(float, line.split()[1:])) for line in CUBE_OBJ.split("\n") if line.startswith("v ")]
    f = [[int(i) - 1 for i in line.split()[1:]] for line in CUBE_OBJ.split("\n") if line.startswith("f ")]
    pos, idx = np.array(v, np.float32), np.array(f, np.uint16).reshape(-1)
    times, slide = np.array([0.0, 1.0], np.float32), np.array([[0, 0, 0], [2, 0, 0]], np.float32)
    blob = pos.tobytes() + idx.tobytes() + times.tobytes() + slide.tobytes()
    o = [0, pos.nbytes, pos.nbytes + idx.nbytes, pos.nbytes + idx.nbytes + times.nbytes]
    views = [{"buffer": 0, "byteOffset": o[k], "byteLength": n}
             for k, n in enumerate((pos.nbytes, idx.nbytes, times.nbytes, slide.nbytes))]
    node = {"mesh": 0} if translation is None else {"mesh": 0, "translation": list(translation)}
    js = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [node],
          "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
          "buffers": [{"byteLength": len(blob),
                       "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
          "bufferViews": views,
          "accessors": [{"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
                         "min": [-0.5] * 3, "max": [0.5] * 3},
                        {"bufferView": 1, "componentType": 5123, "count": len(idx), "type": "SCALAR"},
                        {"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
                        {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}]}
    if translation is None:
        js["animations"] = [{"name": "slide", "samplers": [{"input": 2, "output": 3}],
                             "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]
    path.write_text(json.dumps(js))
    return path


@pytest.mark.gpu
def test_animation_time_renders_the_pose(tmp_path, capsys):
    """--animation slide --time 0.5 draws the cube at x = 1: the same image as a static file with the node
    there (the auto camera frames the posed bounds), and not the image at --time 0."""
    import imageio.v3 as iio

    anim = animated_cube_gltf(tmp_path / "anim.gltf")
    still = animated_cube_gltf(tmp_path / "still.gltf", translation=(1.0, 0.0, 0.0))
    base = ["--env", "none", "--size", "32x24"]
    shots = {}
    for name, args in (("half", [anim, "--animation", "slide", "--time", "0.5"]), ("still", [still]),
                       ("start", [anim, "--time", "0"])):
        code, _, err = run([*args, *base, "-o", tmp_path / f"{name}.png"], capsys)
        assert code == 0, err
        shots[name] = iio.imread(tmp_path / f"{name}.png").astype(int)
    assert np.abs(shots["half"] - shots["still"]).max() <= 1
    # the camera frames each pose, so compare where the cube is with the camera fixed by a setup file
    cols = []
    for t in ("0", "1"):
        code, _, err = run([anim, "--time", t, *fixed_camera(tmp_path), "-o", tmp_path / f"t{t}.png"], capsys)
        assert code == 0, err
        cols.append(cube_column(iio.imread(tmp_path / f"t{t}.png").astype(int)))
    assert cols[1] - cols[0] > 5, cols  # the cube moved right on screen


@pytest.mark.parametrize("args, words", [
    (["--animation", "walk"], ("walk", "not found", "slide")),
    (["--time", "nan"], ("finite",)),
])
def test_animation_argument_errors(tmp_path, capsys, args, words):
    anim = animated_cube_gltf(tmp_path / "anim.gltf")
    code, _, err = run([anim, *args, "--env", "none", "--size", "32x24", "-o", tmp_path / "x.png"], capsys)
    assert_clean_error(code, err, *words)


def test_animation_needs_a_file_with_animations(tmp_path, cube, capsys):
    code, _, err = run(["--animation", "0", "-o", tmp_path / "x.png", "--size", "32x24"], capsys)
    assert_clean_error(code, err, "need a model file")
    code, _, err = run([cube, "--time", "1", "--env", "none", "-o", tmp_path / "x.png", "--size", "32x24"], capsys)
    assert_clean_error(code, err, "no animations")


def skinned_cube_gltf(path):
    """The sliding cube, skinned: the mesh node follows joint node 1 (weight 1), which "slide" moves."""
    import base64

    path = animated_cube_gltf(path)
    js = json.loads(path.read_text())
    js["nodes"] = [{"mesh": 0, "skin": 0}, {}]
    js["scenes"][0]["nodes"] = [0, 1]
    js["skins"] = [{"joints": [1]}]
    js["animations"][0]["channels"][0]["target"]["node"] = 1
    blob = base64.b64decode(js["buffers"][0]["uri"].split(",", 1)[1])
    extra = np.zeros((8, 4), np.uint8).tobytes() + np.tile(np.float32([1, 0, 0, 0]), (8, 1)).tobytes()
    js["bufferViews"] += [{"buffer": 0, "byteOffset": len(blob), "byteLength": 32},
                          {"buffer": 0, "byteOffset": len(blob) + 32, "byteLength": 128}]
    blob += extra
    uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    js["buffers"][0] = {"byteLength": len(blob), "uri": uri}
    js["accessors"] += [{"bufferView": 4, "componentType": 5121, "count": 8, "type": "VEC4"},
                        {"bufferView": 5, "componentType": 5126, "count": 8, "type": "VEC4"}]
    js["meshes"][0]["primitives"][0]["attributes"].update({"JOINTS_0": 4, "WEIGHTS_0": 5})
    path.write_text(json.dumps(js))
    return path


def fixed_camera(tmp_path):
    setup = tmp_path / "cam.json"
    setup.write_text(json.dumps({"camera": {"eye": [1, 1, 6], "target": [1, 0, 0], "yfov": 0.9}}))
    return ["--setup", setup, "--env", "none", "--size", "32x24"]


def cube_column(img):
    return np.nonzero((np.abs(img - img[0, 0]).sum(-1) > 30).any(0))[0].mean()


@pytest.mark.gpu
def test_skinned_model_renders_deformed(tmp_path, capsys):
    """--time moves the skinned cube with its joint (GPU skinning), with no warning on stderr."""
    import imageio.v3 as iio

    path = skinned_cube_gltf(tmp_path / "skinned.gltf")
    cols = []
    for t in ("0", "1"):
        code, _, err = run([path, "--time", t, *fixed_camera(tmp_path), "-o", tmp_path / f"t{t}.png"], capsys)
        assert code == 0 and "undeformed" not in err and not err.strip(), err
        cols.append(cube_column(iio.imread(tmp_path / f"t{t}.png").astype(int)))
    assert cols[1] - cols[0] > 5, cols


@pytest.mark.gpu
def test_frames_over_an_animation(tmp_path, capsys):
    """--frames 3 --fps 2: files at t = 0.25, 0.75, 1.25 (clamped to 1), frame 1 the same image as --time 0.75."""
    import imageio.v3 as iio

    path = skinned_cube_gltf(tmp_path / "skinned.gltf")
    code, out, err = run([path, "--animation", "slide", "--time", "0.25", "--frames", "3", "--fps", "2",
                          *fixed_camera(tmp_path), "-o", tmp_path / "f_%02d.png"], capsys)
    assert code == 0, err
    assert "3 frames" in out
    frames = [iio.imread(tmp_path / f"f_{i:02d}.png").astype(int) for i in range(3)]
    code, _, err = run([path, "--time", "0.75", *fixed_camera(tmp_path), "-o", tmp_path / "one.png"], capsys)
    assert code == 0, err
    assert np.abs(frames[1] - iio.imread(tmp_path / "one.png").astype(int)).max() <= 1
    cols = [cube_column(f) for f in frames]
    assert cols[0] < cols[1] < cols[2], cols


@pytest.mark.gpu
def test_frames_to_a_video(tmp_path, capsys):
    pytest.importorskip("imageio_ffmpeg", reason="the video extra (imageio-ffmpeg) is not installed")
    import imageio.v2 as imageio

    path = skinned_cube_gltf(tmp_path / "skinned.gltf")
    code, _, err = run([path, "--frames", "4", "--fps", "3", *fixed_camera(tmp_path), "-o", tmp_path / "a.mp4"],
                       capsys)
    assert code == 0, err
    reader = imageio.get_reader(tmp_path / "a.mp4", format="FFMPEG")
    frames = [f.astype(float).sum(-1) for f in reader]
    reader.close()
    assert len(frames) == 4 and frames[0].shape == (24, 32)
    centre = [(f.sum(0) * np.arange(32)).sum() / f.sum() for f in frames]  # brightness centroid, x
    assert centre[3] - centre[0] > 3, centre  # the cube moved right (t = 0 to 1)


@pytest.mark.parametrize("args, words", [
    (["--frames", "3", "-o", "{tmp}/single.png"], ("numbered", "%04d")),
    (["--frames", "0", "-o", "{tmp}/f_%02d.png"], ("--frames",)),
    (["--frames", "2", "--fps", "0", "-o", "{tmp}/f_%02d.png"], ("--fps", "positive")),
    (["--frames", "2", "-o", "{tmp}/f_%02d.tif"], ("output",)),  # (.gif is a video type now)
])
def test_frame_argument_errors(tmp_path, capsys, args, words):
    anim = animated_cube_gltf(tmp_path / "anim.gltf")
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    code, _, err = run([anim, *args, "--env", "none", "--size", "32x24"], capsys)
    assert_clean_error(code, err, *words)


def test_video_needs_the_extra(tmp_path, capsys, monkeypatch):
    from benzin.render.api import sequence

    monkeypatch.setattr(sequence, "video_available", lambda: False)
    anim = animated_cube_gltf(tmp_path / "anim.gltf")
    code, _, err = run([anim, "--frames", "2", "--env", "none", "-o", tmp_path / "a.mp4"], capsys)
    assert_clean_error(code, err, "video extra", "imageio-ffmpeg")
    assert not (tmp_path / "a.mp4").exists()
