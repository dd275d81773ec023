"""``benzin render`` as people use it for data: --outputs into a folder, image formats, the camera
beside every image, --explain --json alone on stdout, --turntable videos, and the console: one
error line per mistake, no XDG_RUNTIME_DIR noise, ``benzin view`` without a display, the progress
bar only on a terminal.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from cli_support import assert_clean_error, run, write_cube

SIZE = ["--size", "40x30"]
FAST = ["--env", "none"]  # no environment prefilter: the suite stays lean


@pytest.fixture(scope="module")
def cube(tmp_path_factory):
    return write_cube(tmp_path_factory.mktemp("cli-outputs"))


@pytest.mark.gpu
def test_outputs_into_a_folder(tmp_path, cube, capsys):
    import imageio.v3 as iio

    out = tmp_path / "out"
    code, _, err = run([cube, *SIZE, *FAST, "--outputs", "color,depth:npy,normal:npy,instance,semantic,alpha,hdr",
                        "-o", out, "--transparent"], capsys)
    assert code == 0, err
    assert {p.name for p in out.iterdir()} == {"color.png", "depth.npy", "normal.npy", "instance.png", "semantic.png",
                                               "alpha.png", "hdr.exr", "camera.json", "instance.json",
                                               "semantic.json"}
    color, alpha = iio.imread(out / "color.png"), iio.imread(out / "alpha.png")
    depth = np.load(out / "depth.npy")
    assert color.shape == (30, 40, 4) and np.array_equal(color[..., 3], alpha)  # transparent: RGBA
    assert depth.dtype == np.float32 and np.array_equal(np.isfinite(depth), alpha == 255)
    cam = json.loads((out / "camera.json").read_text())
    assert cam["width"] == 40 and cam["intrinsics"]["fx"] > 0 and len(cam["opencv"]["R"]) == 3
    assert list(json.loads((out / "instance.json").read_text()).values()) == ["cube"]


@pytest.mark.gpu
@pytest.mark.parametrize("ext", [".jpg", ".webp", ".png"])
def test_image_formats_get_their_camera_beside_them(tmp_path, cube, capsys, ext):
    import imageio.v3 as iio

    out = tmp_path / f"a{ext}"
    code, stdout, err = run([cube, *SIZE, *FAST, "-o", out], capsys)
    assert code == 0, err
    assert iio.imread(out).shape == (30, 40, 3) and f"wrote {out}" in stdout
    assert json.loads((tmp_path / "a.camera.json").read_text())["height"] == 30


@pytest.mark.gpu
def test_explain_json_is_pure_json_on_stdout(tmp_path, cube, capsys):
    code, stdout, err = run([cube, *SIZE, *FAST, "-o", tmp_path / "x.png", "--explain", "--json"], capsys)
    assert code == 0, err
    plan = json.loads(stdout)  # nothing else on stdout
    assert "passes" in plan and f"wrote {tmp_path / 'x.png'}" in err


@pytest.mark.gpu
@pytest.mark.parametrize("ext", [".gif", ".mp4"])
def test_turntable_videos(tmp_path, cube, capsys, ext):
    import imageio.v2 as iio2

    out = tmp_path / f"spin{ext}"
    code, _, err = run([cube, *SIZE, *FAST, "--turntable", "5", "-o", out], capsys)
    assert code == 0, err
    frames = [np.asarray(f) for f in iio2.get_reader(out)]
    assert len(frames) == 5 and frames[0].shape[:2] == (30, 40)
    assert np.abs(frames[1].astype(int)[..., :3] - frames[0][..., :3]).mean() > 1  # the camera turned


@pytest.mark.parametrize("args, words", [
    (["--outputs", "colour"], ["--outputs", "unknown 'colour'", "choose from"]),
    (["--outputs", "depth:png"], ["depth can be written as .exr, .npy"]),
    (["--turntable", "5", "-o", "spin.png"], ["numbered name such as out_%04d.png"]),
    (["--turntable", "1", "-o", "spin.gif"], ["--turntable needs at least 2 frames"]),
    (["--bits", "16", "-o", "x.jpg"], ["16 bits need a .png"]),
    (["--turntable", "3", "--outputs", "color"], ["cannot be combined"]),
    (["--turntable", "3", "--frames", "3", "-o", "x.gif"], ["--frames and --turntable cannot be combined"]),
    (["-o", "x.tiff"], ["use a .png, .jpg"]),
    (["--preset", "sun"], None),
])
def test_cli_errors_are_one_line(tmp_path, cube, capsys, args, words, monkeypatch):
    monkeypatch.chdir(tmp_path)
    if words is None:  # argparse refuses the choice itself (exit 2, usage + one error line)
        with pytest.raises(SystemExit) as e:
            run([cube, *SIZE, *args], capsys)
        assert e.value.code == 2 and "invalid choice: 'sun'" in capsys.readouterr().err
        return
    code, _, err = run([cube, *SIZE, *FAST, *args], capsys)
    assert_clean_error(code, err, *words)
    assert not any(p.suffix in (".png", ".gif", ".mp4", ".jpg") for p in tmp_path.iterdir())


def _benzin(args, env, stderr=subprocess.PIPE):
    return subprocess.run([sys.executable, "-m", "benzin", *args], env=env, stdout=subprocess.PIPE, stderr=stderr,
                          text=True, timeout=300)


@pytest.mark.gpu
def test_no_runtime_dir_noise_on_stderr(tmp_path, cube):
    env = {k: v for k, v in os.environ.items() if k != "XDG_RUNTIME_DIR"}
    p = _benzin(["render", str(cube), *SIZE, *FAST, "-o", str(tmp_path / "x.png")], env)
    assert p.returncode == 0 and p.stderr == "", p.stderr


def test_view_without_a_display_is_one_line():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    p = _benzin(["view", "--frames", "1"], env)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1, p.stderr
    assert lines[0].startswith("benzin view: error: a window needs a display"), p.stderr


@pytest.mark.gpu
def test_the_progress_bar_shows_on_a_terminal_only_when_slow(tmp_path, cube):
    """On a pseudo-terminal a render that takes over a second shows the bar on stderr; piped, never."""
    import pty

    env = dict(os.environ)
    import fcntl
    import struct
    import termios

    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal 100 columns wide
    args = ["render", str(cube), "--size", "320x240", "-o", str(tmp_path / "x.png")]  # with the sky: > 1 s here
    p = _benzin(args, env, stderr=slave)
    os.close(slave)
    seen = b""
    try:
        while chunk := os.read(master, 4096):
            seen += chunk
    except OSError:  # the terminal closed when the process ended
        pass
    os.close(master)
    assert p.returncode == 0
    # the bar's stages, then cleared (leave=False); its last step is drawn only if it outlasts tqdm's 0.1 s
    assert b"benzin render: " in seen and b"1/3" in seen and b"first frame" in seen, seen
    assert seen.endswith(b"\r") and seen.split(b"\r")[-2].strip() == b"", seen
    piped = _benzin(args, env)
    assert piped.stderr == "", piped.stderr
