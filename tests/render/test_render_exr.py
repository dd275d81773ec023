"""EXR output: benzin's own half-float writer and the OpenEXR-package path, read back by the OpenEXR
reference library.

Proves the file is valid OpenEXR (the official reader parses it: uncompressed, RGB half channels;
or ZIP float32 through the package), one-channel files included (depth), and holds exactly the HDR
buffer the renderer produced (bit-exact after the float16 round trip), including values above 1
that an 8-bit PNG would clip."""

import numpy as np
import pytest

from benzin.cli import main
from benzin.render.api.exr import write_exr

OpenEXR = pytest.importorskip("OpenEXR", reason="the OpenEXR reference reader is a dev extra (pip install OpenEXR)")


def read_rgb(path):
    with OpenEXR.File(str(path)) as f:
        ch = f.channels()
        if "RGB" in ch:
            return np.asarray(ch["RGB"].pixels, np.float32)
        return np.stack([np.asarray(ch[k].pixels, np.float32) for k in "RGB"], axis=-1)


def test_writer_round_trip(tmp_path):
    img = np.random.default_rng(1).uniform(0, 300, (9, 13, 3)).astype(np.float32)
    img[0, 0] = (np.nan, np.inf, -1.0)
    write_exr(tmp_path / "a.exr", img, half=True)
    got = read_rgb(tmp_path / "a.exr")
    want = np.nan_to_num(img, nan=0.0, posinf=65504.0).astype(np.float16).astype(np.float32)
    assert got.shape == (9, 13, 3)
    assert np.array_equal(got, want)


@pytest.mark.parametrize("half", [True, False])
def test_one_channel_files_round_trip(tmp_path, half):
    from benzin.render.api.exr import read_exr

    depth = np.random.default_rng(2).uniform(0.1, 50.0, (7, 11)).astype(np.float32)
    depth[0, :3] = np.inf  # background
    write_exr(tmp_path / "d.exr", depth, half=half)
    with OpenEXR.File(str(tmp_path / "d.exr")) as f:
        assert list(f.channels()) == ["Y"]
    got = read_exr(tmp_path / "d.exr")
    want = depth.astype(np.float16).astype(np.float32) if half else depth  # inf stays inf
    assert got.shape == (7, 11) and np.array_equal(got, want)


@pytest.mark.gpu
def test_cli_writes_the_hdr_buffer(tmp_path):
    assert main(["render", "-o", str(tmp_path / "f.exr"), "--size", "48x27", "--point-lights", "6"]) == 0
    assert main(["render", "-o", str(tmp_path / "f.npy"), "--size", "48x27", "--point-lights", "6"]) == 0
    exr, npy = read_rgb(tmp_path / "f.exr"), np.load(tmp_path / "f.npy")
    assert exr.shape == (27, 48, 3)
    assert np.array_equal(exr, npy.astype(np.float16).astype(np.float32))
    assert exr.max() > 1.0  # HDR: the emissive markers and the sky exceed display white


@pytest.mark.parametrize("half", [True, False])
def test_exr_environments_load(tmp_path, half):
    from benzin.render.environment import load_equirect

    env = np.random.default_rng(3).uniform(0, 40, (8, 16, 3)).astype(np.float32)
    write_exr(tmp_path / "sky.exr", env, half=half)
    got = load_equirect(tmp_path / "sky.exr")
    want = env.astype(np.float16).astype(np.float32) if half else env
    assert got.shape == (8, 16, 3) and np.array_equal(got, want)
