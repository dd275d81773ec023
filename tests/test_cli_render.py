"""``benzin render`` through ``benzin.cli.main``: clear errors (exit 2, one line on stderr, no
traceback), ``--explain``, reproducible ``--setup`` files, 16-bit PNG output.

Renders are tiny (32x24) and use a generated OBJ cube with ``--env none`` so the suite stays fast.
"""

import json
import os

import numpy as np
import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

CUBE_OBJ = """\
v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5
v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5
f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6
"""


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "cube.obj"
    p.write_text(CUBE_OBJ)
    return p


def run(argv, capsys):
    from benzin.cli import main

    code = main(["render", *map(str, argv)])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def assert_clean_error(code, err, *words):
    assert code == 2, err
    lines = [l for l in err.strip().splitlines() if l.strip()]
    assert len(lines) == 1, f"expected one error line, got:\n{err}"
    assert "Traceback" not in err and lines[0].startswith("benzin render: error:")
    for w in words:
        assert w.lower() in lines[0].lower(), lines[0]


def test_unknown_scene_file(tmp_path, capsys):
    """A scene path that does not exist: exit 2, the path named in one line."""
    code, _, err = run([tmp_path / "nope.glb", "-o", tmp_path / "x.png", "--size", "32x24"], capsys)
    assert_clean_error(code, err, "nope.glb", "not found")
    assert not (tmp_path / "x.png").exists()


@pytest.mark.gpu
def test_unreadable_env(tmp_path, cube, capsys):
    """--env pointing at a file that is not an HDR image: exit 2, the file named, no traceback."""
    bad = tmp_path / "garbage.hdr"
    bad.write_bytes(b"this is not a radiance file\x00\x01\x02" * 10)
    code, _, err = run([cube, "--env", bad, "-o", tmp_path / "x.png", "--size", "32x24"], capsys)
    assert_clean_error(code, err, "garbage.hdr")


@pytest.mark.parametrize("size", ["0x10", "10x0", "100000x10", "abc"])
def test_impossible_size(tmp_path, cube, capsys, size):
    """Sizes below 1 or beyond the adapter's texture limit, or not WxH: exit 2 with one clear line."""
    code, _, err = run([cube, "--env", "none", "-o", tmp_path / "x.png", "--size", size], capsys)
    assert_clean_error(code, err, "size")


@pytest.mark.gpu
def test_explain_prints_plan(tmp_path, cube, capsys):
    """--explain prints the compiled plan (passes in order, resources) after writing the image; --json parses."""
    code, out, err = run([cube, "--env", "none", "-o", tmp_path / "x.png", "--size", "32x24", "--explain", "--lighting",
                          "fragment"], capsys)
    assert code == 0, err
    assert "passes (in order):" in out and "gbuffer" in out and "lighting" in out and "tonemap" in out
    assert "env.cubemap" not in out and "sky" not in out.split("resources:")[0]
    code, out, err = run([cube, "--env", "none", "-o", tmp_path / "x.png", "--size", "32x24", "--explain", "--json"],
                         capsys)
    assert code == 0, err
    plan = json.loads(out[: out.rindex("}") + 1])
    assert "gbuffer" in json.dumps(plan)


@pytest.mark.gpu
def test_antialias_option(tmp_path, cube, capsys):
    """--antialias reaches the renderer: the plan has the SSAA resolve (and FXAA's pass); a bad mode is an exit 2."""
    code, out, err = run([cube, "--env", "none", "-o", tmp_path / "x.png", "--size", "32x24", "--explain",
                          "--antialias", "ssaa4"], capsys)
    assert code == 0, err
    assert "aa.resolve" in out and "64x48" in out
    code, out, err = run([cube, "--env", "none", "-o", tmp_path / "x.png", "--size", "32x24", "--explain",
                          "--antialias", "fxaa"], capsys)
    assert code == 0 and "fxaa" in out and "aa.resolve" not in out, err
    with pytest.raises(SystemExit) as exc:  # argparse's choices: usage line + exit 2
        run([cube, "-o", tmp_path / "x.png", "--antialias", "msaa"], capsys)
    assert exc.value.code == 2 and "msaa" in capsys.readouterr().err


@pytest.mark.gpu
def test_setup_file_reproduces_image(tmp_path, cube, capsys):
    """A --setup JSON with camera, lights, ambient, env null and tonemap renders the same bytes
    twice, and its lights matter (a different intensity changes the image)."""
    import imageio.v3 as iio

    setup = {"width": 40, "height": 30,
             "camera": {"eye": [1.5, 1.2, 2.0], "target": [0, 0, 0], "yfov": 0.8, "znear": 0.01},
             "lights": [{"type": "directional", "direction": [-0.3, -1, -0.5], "intensity": 2.0},
                        {"type": "point", "position": [1, 1, 1], "intensity": 3.0, "range": 5},
                        {"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "intensity": 4.0}],
             "ambient": 0.0, "env": None, "tonemap": "none", "background": [0.1, 0.2, 0.3]}
    sp = tmp_path / "setup.json"
    sp.write_text(json.dumps(setup))
    imgs = []
    for k in range(2):
        out = tmp_path / f"s{k}.png"
        code, _, err = run([cube, "--setup", sp, "-o", out], capsys)
        assert code == 0, err
        imgs.append(iio.imread(out))
    assert imgs[0].shape == (30, 40, 3)
    assert np.array_equal(imgs[0], imgs[1])
    # background 0.1,0.2,0.3 sRGB-encoded
    assert np.allclose(imgs[0][0, 0] / 255.0, [0.349, 0.484, 0.584], atol=2 / 255)
    setup["lights"][0]["intensity"] = 0.5
    sp.write_text(json.dumps(setup))
    code, _, err = run([cube, "--setup", sp, "-o", tmp_path / "s2.png"], capsys)
    assert code == 0, err
    assert not np.array_equal(iio.imread(tmp_path / "s2.png"), imgs[0])


def test_bad_setup_file(tmp_path, cube, capsys):
    """An invalid setup (unknown key) is a clean exit-2 error naming the file."""
    sp = tmp_path / "bad.json"
    sp.write_text(json.dumps({"camra": {}}))
    code, _, err = run([cube, "--setup", sp, "-o", tmp_path / "x.png"], capsys)
    assert_clean_error(code, err, "bad.json", "camra")


def read_png16(path):
    """Decode a non-interlaced, filter-0 16-bit RGB PNG (as benzin writes; Pillow reads 48-bit PNGs as 8-bit)."""
    import struct
    import zlib

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype = ihdr[:4]
    assert depth == 16 and ctype == 2, ihdr
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + w * 6)
    assert (raw[:, 0] == 0).all(), "only filter type 0 is decoded here"
    return raw[:, 1:].copy().view(">u2").reshape(h, w, 3).astype(np.uint16)


@pytest.mark.gpu
def test_png16(tmp_path, cube, capsys):
    """--bits 16 writes a 16-bit PNG (IHDR bit depth 16, decoded dtype uint16) whose values agree with
    the 8-bit output within 1/255 on average."""
    import imageio.v3 as iio

    o16, o8 = tmp_path / "x16.png", tmp_path / "x8.png"
    args = [cube, "--env", "none", "--size", "32x24", "--tonemap", "neutral"]
    code, _, err = run([*args, "-o", o16, "--bits", "16"], capsys)
    assert code == 0, err
    code, _, err = run([*args, "-o", o8], capsys)
    assert code == 0, err
    a16, a8 = read_png16(o16), iio.imread(o8)
    assert a16.dtype == np.uint16 and a16.shape == (24, 32, 3)
    assert a16.max() > 256, "16-bit values must use the 16-bit range"
    assert np.abs(a16 / 65535.0 * 255.0 - a8).mean() <= 1.0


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
    setup = tmp_path / "cam.json"
    setup.write_text(json.dumps({"camera": {"eye": [1, 1, 6], "target": [1, 0, 0], "yfov": 0.9}}))
    cols = []
    for t in ("0", "1"):
        code, _, err = run([anim, "--time", t, "--setup", setup, *base, "-o", tmp_path / f"t{t}.png"], capsys)
        assert code == 0, err
        img = iio.imread(tmp_path / f"t{t}.png").astype(int)
        cols.append(np.nonzero((np.abs(img - img[0, 0]).sum(-1) > 30).any(0))[0].mean())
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


@pytest.mark.gpu
def test_variant_selects_materials(tmp_path, capsys):
    """--variant NAME draws the KHR_materials_variants materials of that name (the sphere turns red /
    green / blue, the default stays grey); an unknown name is one error line listing the variants."""
    import imageio.v3 as iio

    from benzin.bench.oracle_ext_models import variants_test

    model = variants_test(tmp_path / "Variants.gltf")
    args = [model, "--env", "none", "--size", "32x24", "--tonemap", "none", "--exposure", "3"]
    dominant = {}
    for name in ("red", "green", "blue", None):
        out = tmp_path / f"{name}.png"
        code, _, err = run([*args, "-o", out, *(["--variant", name] if name else [])], capsys)
        assert code == 0, err
        rgb = iio.imread(out)[..., :3].astype(float)
        lit = rgb.sum(-1) > 30
        assert lit.sum() > 100, (name, lit.sum())
        mean = rgb[lit].mean(0)
        dominant[name] = int(np.argmax(mean)) if np.ptp(mean) > 20 else None
    assert dominant == {"red": 0, "green": 1, "blue": 2, None: None}, dominant
    code, _, err = run([*args, "-o", tmp_path / "x.png", "--variant", "purple"], capsys)
    assert_clean_error(code, err, "purple", "red")


@pytest.mark.gpu
@pytest.mark.parametrize("mode, planned", [("all", True), ("sun", True), ("none", False)])
def test_shadows_option_and_the_setup_files_shadow_key(cube, tmp_path, capsys, mode, planned):
    """``--shadows`` decides whether the sun (its setup entry asks with "shadow": true) casts; a point
    light that asks casts only under "all"; the plan shows the shadow pass or leaves it out."""
    setup = tmp_path / "setup.json"
    setup.write_text(json.dumps({"lights": [
        {"type": "directional", "direction": [0.3, -1, 0.2], "intensity": 2.0, "shadow": True},
        {"type": "point", "position": [0, 2, 0], "intensity": 3.0, "shadow": True}]}))
    code, out, err = run([cube, "-o", tmp_path / "s.png", "--size", "32x24", "--env", "none", "--setup", setup,
                          "--shadows", mode, "--explain"], capsys)
    assert code == 0, err
    assert ("shadow.atlas" in out) == planned
    if planned:  # the sun's cascades (2 x 2 tiles), and under "all" the local lights' square beside them
        atlas = next(l for l in out.splitlines() if l.strip().startswith("shadow.atlas")).split()[2]
        w, h = (int(v) for v in atlas.split("x"))
        assert (w > h) == (mode == "all"), atlas


def test_setup_shadow_key_must_be_a_boolean(cube, tmp_path, capsys):
    setup = tmp_path / "setup.json"
    setup.write_text(json.dumps({"lights": [{"type": "point", "position": [0, 2, 0], "shadow": "yes"}]}))
    code, _, err = run([cube, "-o", tmp_path / "s.png", "--size", "32x24", "--setup", setup], capsys)
    assert_clean_error(code, err, "lights[0].shadow", "true or false")
