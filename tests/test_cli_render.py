"""``benzin render`` through ``benzin.cli.main``: clear errors (exit 2, one line on stderr, no
traceback), ``--explain``, reproducible ``--setup`` files, 16-bit PNG output, ``--variant``, ``--shadows``
(animated files, ``--time`` and ``--frames``: test_cli_animation.py).

Renders are tiny (32x24) and use a generated OBJ cube with ``--env none`` so the suite stays fast.
"""

import json

import numpy as np
import pytest

from cli_support import assert_clean_error, run, write_cube


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    return write_cube(tmp_path_factory.mktemp("cli"))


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
                          "fragment", "--geometry", "raster"], capsys)
    assert code == 0, err
    assert "passes (in order):" in out and "gbuffer" in out and "lighting" in out and "tonemap" in out
    assert "env.cubemap" not in out and "sky" not in out.split("resources:")[0]
    code, out, err = run([cube, "--env", "none", "-o", tmp_path / "x.png", "--size", "32x24", "--explain", "--json",
                          "--geometry", "raster"], capsys)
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
def test_hdr_format_option(tmp_path, cube, capsys):
    """--hdr-format reaches the plan's HDR target; an adapter without float32-filterable / -blendable (OpenGL
    llvmpipe) answers rgba32float with exit 2 and one line naming the setting."""
    from benzin.gpu.device import default_device

    dev = default_device()
    code, out, err = run([cube, "--env", "none", "-o", tmp_path / "x.npy", "--size", "32x24", "--explain",
                          "--hdr-format", "rgba32float"], capsys)
    if dev.has("float32-filterable") and dev.has("float32-blendable"):
        assert code == 0, err
        assert "HDR_FORMAT=rgba32float" in out and np.load(tmp_path / "x.npy").dtype == np.float32
    else:
        assert_clean_error(code, err, "hdr_format", "float32")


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
