"""Hostile command lines and setup files (issue 11 items 6, 7, 9, 12): exit 2, one line on stderr,
no traceback, and the error comes before any model is loaded or frame rendered where it can."""

import json
import os
import sys

import numpy as np
import pytest

from benzin.cli import main

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

TRI_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


@pytest.fixture
def tri(tmp_path):
    p = tmp_path / "tri.obj"
    p.write_text(TRI_OBJ)
    return p


def cli(argv, capsys):
    code = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def one_error_line(code, err, *words):
    lines = [l for l in err.splitlines() if l.strip()]
    assert code == 2 and len(lines) == 1 and "Traceback" not in err, (code, err)
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("argv, words", [
    (["--exposure", "1e6"], ["exposure", "126"]),
    (["--exposure", "-200"], ["exposure"]),
    (["--point-lights", "-5"], ["--point-lights", "0..10000", "-5"]),
    (["--point-lights", "10000000"], ["--point-lights", "10000000"]),
    (["--size", "64x64x3"], ["--size"]),
])
def test_bad_arguments_fail_before_loading(tri, tmp_path, capsys, argv, words):
    one_error_line(*cli(["render", tri, "-o", tmp_path / "o.png", "--env", "none", *argv], capsys)[::2], *words)


@pytest.mark.parametrize("setup, words", [
    ({"exposure": 2000}, ["exposure", "126"]),
    ({"camera": {"yfov": 1e-300}}, ["yfov", "1e-300"]),
    ({"camera": {"znear": 1e-300}}, ["znear", "1e-300"]),
    ({"camera": {"eye": [1e300, 0, 0]}}, ["camera.eye"]),
    ({"camera": {"eye": [0, 0, 3], "target": [0, 0, 0], "up": [0, 0, 0]}}, ["camera.up"]),
    ({"camera": {"fov": 1}}, ["unknown keys", "fov"]),
    ({"background": [1e39, 0, 0]}, ["background"]),
    ({"ambient": -1}, ["ambient"]),
    ({"lights": [{"type": "point", "position": [0, 1, 0], "intensity": -5}]}, ["intensity"]),
    ({"lights": [{"type": "point", "position": [0, 1, 0], "color": [2, 1, 1]}]}, ["color"]),
    ({"lights": [{"type": "spot", "position": [0, 1, 0], "innerConeAngle": 1.0, "outerConeAngle": 0.5}]},
     ["ConeAngle"]),
])
def test_setup_values_float32_cannot_hold_are_refused(tri, tmp_path, capsys, setup, words):
    """These passed validation and rendered a black frame with exit 0 (or raised LinAlgError)."""
    p = tmp_path / "setup.json"
    p.write_text(json.dumps(setup))
    argv = ["render", tri, "-o", tmp_path / "o.png", "--env", "none", "--setup", p]
    line = one_error_line(*cli(argv, capsys)[::2], *words)
    assert str(p) in line


def test_setup_file_that_is_a_fifo_does_not_hang(tri, tmp_path, capsys):
    os.mkfifo(tmp_path / "pipe.json")
    argv = ["render", tri, "-o", tmp_path / "o.png", "--setup", tmp_path / "pipe.json"]
    one_error_line(*cli(argv, capsys)[::2], "FIFO")


def test_output_path_is_checked_before_rendering(tri, tmp_path, capsys, monkeypatch):
    import benzin.render.renderer as renderer

    def no_render(*a, **k):
        raise AssertionError("rendered before checking the output path")

    monkeypatch.setattr(renderer.Renderer, "render", no_render)
    (tmp_path / "folder.png").mkdir()
    (tmp_path / "file").write_text("x")
    cases = [(tmp_path / "folder.png", "is a folder"), (tmp_path / "file" / "o.png", "not a folder"),
             (tmp_path / "missing" / "o.png", "does not exist")]
    if os.path.isdir("/proc/self") and sys.platform.startswith("linux"):
        cases.append(("/proc/benzin-out.png", "cannot be written"))
    for out, words in cases:
        one_error_line(*cli(["render", tri, "-o", out, "--env", "none"], capsys)[::2], words)


def test_messages_are_one_line_and_name_the_file_once(tmp_path, capsys):
    weird = tmp_path / "two\nlines.glb"
    weird.write_bytes(b"not a glb")
    code, out, err = cli(["render", weird, "-o", tmp_path / "o.png"], capsys)
    line = one_error_line(code, err, "two\\nlines.glb", "magic")
    assert line.count("lines.glb") == 1
    code, out, err = cli(["inspect", weird], capsys)
    assert code == 2 and out.count("lines.glb") == 1 and len(out.strip().splitlines()) == 1, out
    (tmp_path / "dir.glb").mkdir()
    os.mkfifo(tmp_path / "fifo.glb")
    for name, words in (("dir.glb", "is a folder"), ("fifo.glb", "is a FIFO"), ("none.glb", "file not found")):
        one_error_line(*cli(["render", tmp_path / name, "-o", tmp_path / "o.png"], capsys)[::2], words)


def test_warnings_are_one_line(tmp_path, capsys):
    """Python's default warning format adds a source line (two lines, a code path): not for users."""
    from benzin.cli import one_line

    assert one_line("a\nb\tc") == "a\\nb\\tc"
    p = tmp_path / "pts.gltf"
    pos = np.zeros((3, 3), np.float32).tobytes()
    import base64

    uri = "data:application/octet-stream;base64," + base64.b64encode(pos).decode()
    p.write_text(json.dumps({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 36, "uri": uri}],
                             "bufferViews": [{"buffer": 0, "byteLength": 36}],
                             "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
                             "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                             "extensionsUsed": ["KHR_materials_pbrSpecularGlossiness"],
                             "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}]}))
    code, out, err = cli(["inspect", p], capsys)
    assert code == 0 and err.count("\n") == 1 and "KHR_materials_pbrSpecularGlossiness" in err, err


def test_view_without_a_display_is_an_error_not_an_abort(capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    one_error_line(*cli(["view", "--frames", "1"], capsys)[::2], "display")


def test_internal_errors_are_one_line_too(capsys, monkeypatch):
    import benzin.cli.info_cmd as info

    monkeypatch.setattr(info, "_collect", lambda args: 1 / 0)
    code, out, err = cli(["info"], capsys)
    assert code == 1 and len(err.strip().splitlines()) == 1 and "ZeroDivisionError" in err and "Traceback" not in err
