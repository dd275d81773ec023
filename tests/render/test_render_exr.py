"""EXR output: benzin's own half-float writer, read back by the OpenEXR reference library.

Proves the file is valid OpenEXR (the official reader parses it: uncompressed, RGB half channels)
and holds exactly the HDR buffer the renderer produced (bit-exact after the float16 round trip),
including values above 1 that an 8-bit PNG would clip."""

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
    write_exr(tmp_path / "a.exr", img)
    got = read_rgb(tmp_path / "a.exr")
    want = np.nan_to_num(img, nan=0.0, posinf=65504.0).astype(np.float16).astype(np.float32)
    assert got.shape == (9, 13, 3)
    assert np.array_equal(got, want)


@pytest.mark.gpu
def test_cli_writes_the_hdr_buffer(tmp_path):
    assert main(["render", "-o", str(tmp_path / "f.exr"), "--size", "48x27", "--point-lights", "6"]) == 0
    assert main(["render", "-o", str(tmp_path / "f.npy"), "--size", "48x27", "--point-lights", "6"]) == 0
    exr, npy = read_rgb(tmp_path / "f.exr"), np.load(tmp_path / "f.npy")
    assert exr.shape == (27, 48, 3)
    assert np.array_equal(exr, npy.astype(np.float16).astype(np.float32))
    assert exr.max() > 1.0  # HDR: the emissive markers and the sky exceed display white
