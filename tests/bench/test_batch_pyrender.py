"""The batch benchmark's pyrender loop renders the job benzin renders: same cameras, plausible pixels.

2 of the job's procedural models (a torus, a box) x 2 of its random views at 48x48, colour + depth +
instance, through pyrender's EGL platform (Mesa llvmpipe here). Checked per frame against ground truth
that needs neither renderer: every covered pixel's depth lies within the model's bounding sphere seen
from that camera (view-axis distance to the centre +- radius), the background has infinite depth and
id 0, the covered pixels' colour is not the background's; and against benzin's own frames of the same
job: the two coverage masks agree to a few edge pixels (the cameras are the same). Skips with pyrender's
reason when pyrender (the ``compare`` extra) or an OpenGL platform for it is missing.
"""

import json
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

SIZE, VIEWS = 48, 2


@pytest.fixture(scope="module")
def job(tmp_path_factory):
    import importlib.util

    from benzin.bench.batch_throughput import make_models, peer_config, run_peer

    if importlib.util.find_spec("pyrender") is None:
        pytest.skip("pyrender not installed (pip install 'benzin[compare]')")
    work = tmp_path_factory.mktemp("pyrender-job")
    models = make_models(work / "models", 3)[1:]  # two procedural models (the helmet's textures: time only)
    row = run_peer("pyrender", peer_config(models, VIEWS, SIZE, work, budget_s=60.0), work, "pyrender")
    if row.get("skipped"):
        pytest.skip(row["skipped"])
    assert not row.get("error"), row
    return work, models, row


def _frames(folder: Path, v: int):
    import imageio.v3 as iio

    return (iio.imread(folder / f"{v:06d}_color.png"), np.load(folder / f"{v:06d}_depth.npy"),
            iio.imread(folder / f"{v:06d}_instance.png"))


def _edge(mask):
    """Pixels whose 3x3 neighbourhood holds both covered and uncovered pixels."""
    p = np.pad(mask, 1, mode="edge")
    h, w = mask.shape
    shifts = [p[i:i + h, j:j + w] for i in range(3) for j in range(3)]
    return np.any(shifts, axis=0) & ~np.all(shifts, axis=0)


def test_pyrender_frames_have_plausible_colour_and_depth(job):
    from benzin.batch.cameras import bounding_sphere
    from benzin.scene import load_model

    work, models, row = job
    assert row["frames"] == len(models) * VIEWS and row["outputs"] == ["color", "depth", "instance"], row
    config = json.loads((work / "peers.json").read_text())
    for path, spec in zip(models, config["models"]):
        center, radius = bounding_sphere(load_model(path))
        for v, cam in enumerate(spec["cameras"]):
            color, depth, ids = _frames(work / "pyrender" / path.stem, v)
            assert color.shape == (SIZE, SIZE, 3) and color.dtype == np.uint8
            assert depth.shape == (SIZE, SIZE) and depth.dtype == np.float32 and ids.dtype == np.uint16
            covered = ids > 0
            assert 0.01 < covered.mean() < 0.9, (path.stem, v, covered.mean())
            # background: inf depth and id 0. pyrender's colour + depth pass is 4x multisampled and its depth
            # resolve takes one sample (not the pixel centre, where the id pass samples): they differ on edges only
            finite, edge = np.isfinite(depth), _edge(covered)
            assert not ((finite != covered) & ~edge).any(), (path.stem, v)
            pose = np.asarray(cam["world_from_camera"])
            centre_z = float(np.dot(np.asarray(center) - pose[:3, 3], -pose[:3, 2]))  # view axis is -z
            tol = 1e-3 * (centre_z + radius)  # the 24-bit depth buffer's quantisation at this range, with margin
            z = depth[finite]
            assert z.min() >= centre_z - radius - tol and z.max() <= centre_z + radius + tol, \
                (path.stem, v, z.min(), z.max(), centre_z, radius)
            background = color[~covered & ~edge]  # the colour's edge pixels are multisample blends
            assert np.ptp(background, axis=0).max() <= 1  # one flat colour (pyrender has no sky)
            inside = color[covered & ~edge].astype(int)
            differs = np.abs(inside - background[0].astype(int)).max(axis=1) > 4
            assert differs.mean() > 0.5 and inside.max() > 0, (path.stem, v, differs.mean())


@pytest.mark.gpu
def test_pyrender_sees_what_benzin_sees(job):
    from benzin.batch import run
    from benzin.bench.batch_throughput import ROWS

    work, models, _ = job
    out = work / "benzin"
    res = run({"models": [str(p) for p in models], "output": str(out), "size": SIZE,
               "cameras": {"type": "random", "count": VIEWS, "seed": 1, "distance": [1.0, 1.4]},
               "outputs": ROWS["benzin-color-depth-instance"], "render": {"cube_size": 32}})
    assert res.exit_code == 0, res.to_dict()
    for path in models:
        for v in range(VIEWS):
            import imageio.v3 as iio

            ours = iio.imread(out / path.stem / "frames" / f"{v:06d}_instance.png") > 0
            theirs = _frames(work / "pyrender" / path.stem, v)[2] > 0
            # same cameras, same pixel-centre sampling: only pixels whose centre sits on an edge may differ
            assert (ours != theirs).sum() <= 0.01 * ours.size, (path.stem, v, int((ours != theirs).sum()))
