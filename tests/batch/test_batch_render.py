"""The batch on the GPU (lavapipe / llvmpipe): the issue's small job, determinism, failures, Ctrl-C,
a killed run resumed, supersampling, lighting rotation, and the intrinsics against the rasteriser."""

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gpu


def test_small_job_renders_every_frame_once(local_run, bt):
    import imageio.v3 as iio

    out, res = local_run
    assert res.status == "complete" and res.exit_code == 0, res.to_dict()
    assert (res.frames_total, res.frames_rendered, res.models_done) == (12, 12, 3)
    bt.check_complete(out)
    for key in ("box", "sphere", "helmet"):
        doc = json.loads((out / key / "cameras.json").read_text())
        assert len(doc["views"]) == 4 and len(doc["frames"]) == 4 and doc["width"] == 64
        images = [iio.imread(out / key / "frames" / f"{i:06d}_color.png") for i in range(4)]
        assert all(im.shape == (64, 64, 3) and im.dtype == np.uint8 for im in images)
        assert min(float(np.abs(images[i].astype(int) - images[i + 1]).mean()) for i in range(3)) > 1.0  # views differ


def test_same_job_gives_byte_identical_files(local_run, small_job, bt, tmp_path):
    from benzin.batch import run

    again = tmp_path / "again"
    assert run(small_job, output=again, progress=False).exit_code == 0
    assert bt.tree_hashes(again) == bt.tree_hashes(local_run[0])
    assert len(bt.tree_hashes(again)) == 12 * 2 + 3


def test_hdr_exr_reads_back_with_the_reference_reader(local_run):
    OpenEXR = pytest.importorskip("OpenEXR")
    from benzin.batch.manifest import read_records

    rec = next(r for r in read_records(local_run[0] / "manifest.jsonl") if r["kind"] == "frame")
    with OpenEXR.File(str(local_run[0] / rec["files"]["hdr"]["path"])) as f:
        rgb = f.channels()["RGB"].pixels
    assert rgb.shape == (64, 64, 3) and np.isfinite(rgb).all() and rgb.max() > 0.05


def test_a_broken_model_is_logged_and_the_batch_goes_on(models_dir, bt, tmp_path):
    from benzin.batch import run
    from benzin.batch.manifest import read_records

    cams = {"type": "orbit", "views": 2}
    job = bt.write_job(models_dir, "broken.json", models=["box.glb", "broken.glb", "sphere.glb"], cameras=cams)
    res = run(job, output=tmp_path / "goes-on", progress=False)
    assert res.exit_code == 1 and res.status == "failed" and list(res.failed) == ["broken"]
    assert res.failed["broken"].startswith("load: AssetError: ") and res.models_done == 2
    failed = [r for r in read_records(tmp_path / "goes-on" / "manifest.jsonl") if r["kind"] == "failed"]
    assert failed == [{"kind": "failed", "model": "broken", "stage": "load", "error": res.failed["broken"][6:]}]
    bt.check_complete(tmp_path / "goes-on", frames=4)
    res = run(job, output=tmp_path / "fast", progress=False, fail_fast=True)
    assert res.exit_code == 1 and res.frames_rendered == 2 and not (tmp_path / "fast" / "sphere").exists()


def test_ctrl_c_stops_after_the_frames_in_flight_and_resume_finishes(local_run, small_job, bt, tmp_path,
                                                                      monkeypatch, capsys):
    from benzin.cli import main

    out = tmp_path / "interrupted"
    real_replace, count = os.replace, [0]

    def replace(src, dst):
        count[0] += 1
        if count[0] == 9:  # inside the third frame (job.json, cameras.json, 2 files per frame)
            signal.raise_signal(signal.SIGINT)  # the handler runs on the main thread, as a real Ctrl-C
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    assert main(["batch", str(small_job), "-o", str(out), "--no-progress"]) == 130
    monkeypatch.setattr(os, "replace", real_replace)
    assert "interrupted" in capsys.readouterr().err
    done = bt.frame_records(out)
    assert 3 <= len(done) < 12  # stopped early, after the frames already being encoded
    bt.check_complete(out, frames=len(done))
    assert main(["batch", str(small_job), "-o", str(out), "--no-progress"]) == 2  # no silent overwrite
    assert main(["batch", str(small_job), "-o", str(out), "--no-progress", "--resume"]) == 0
    bt.check_complete(out)
    assert bt.tree_hashes(out) == bt.tree_hashes(local_run[0])


KILLER = textwrap.dedent("""
    import os, signal, sys
    from benzin.batch import manifest
    logged, real_append, real_replace = [0], manifest.Manifest.append, os.replace
    def append(self, records):
        real_append(self, records)
        logged[0] += sum(r["kind"] == "frame" for r in records)
    def replace(src, dst):
        if logged[0] >= int(sys.argv[1]):  # k frames are in the log: die between a temp file and its rename
            os.kill(os.getpid(), signal.SIGKILL)
        return real_replace(src, dst)
    manifest.Manifest.append, os.replace = append, replace
    from benzin.cli import main
    sys.exit(main(["batch", sys.argv[2], "-o", sys.argv[3], "--no-progress"]))
""")


def test_a_killed_run_resumes_to_the_same_files(local_run, small_job, bt, tmp_path):
    from benzin.batch import run

    out = tmp_path / "killed"
    proc = subprocess.run([sys.executable, "-c", KILLER, "3", str(small_job), str(out)], capture_output=True,
                          text=True, timeout=120, env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert proc.returncode == -signal.SIGKILL, proc.stderr[-2000:]
    done = bt.frame_records(out)
    assert 3 <= len(done) < 12 and list(out.rglob(".*.tmp"))  # the dead writer's temp file is there
    res = run(small_job, output=out, resume=True, progress=False)
    assert res.exit_code == 0 and res.frames_skipped == len(done) and res.frames_rendered == 12 - len(done)
    bt.check_complete(out)
    assert bt.tree_hashes(out) == bt.tree_hashes(local_run[0])


def test_dry_run_counts_frames_and_disk(small_job, local_run, capsys):
    from benzin.cli import main

    assert main(["batch", str(small_job), "--dry-run", "-o", str(local_run[0])]) == 0
    text = capsys.readouterr().out
    assert "3 models x 1 lightings x 4 views = 12 frames at 64x64" in text and "24 files" in text
    assert main(["batch", str(small_job), "--dry-run", "--json", "-o", str(local_run[0])]) == 0
    est = json.loads(capsys.readouterr().out)
    assert est["frames"] == 12 and est["frames_done"] == 12
    assert est["bytes_per_frame"]["hdr"] == 64 * 64 * 3 * 2  # uncompressed half-float EXR pixels


def test_antialias_is_the_renderers_resolve_of_a_render_at_twice_the_size(models_dir, bt, tmp_path):
    """The job's antialias is RenderSettings.antialias: hdr is the float64 Blackman-Harris resolve
    (tests/render/aa_reference.py) of a one-sample render at twice the size, colour its tonemap; depth
    is the sample under each pixel centre of that render, bit for bit (never a mean)."""
    import importlib.util

    from benzin.batch import run
    from benzin.color import linear_to_srgb
    from benzin.render.api.tonemap_cpu import tonemap
    from benzin.render.settings import RenderSettings

    import imageio.v3 as iio

    spec = importlib.util.spec_from_file_location("benzin_test_aa_reference",
                                                  Path(__file__).resolve().parents[1] / "render" / "aa_reference.py")
    aa = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(aa)
    common = dict(models=["sphere.glb"], cameras={"type": "orbit", "views": 1},
                  outputs={"color": "png", "hdr": "npy", "depth": "npy"})
    big = bt.write_job(models_dir, "big.json", size=64, **common)
    small = bt.write_job(models_dir, "ssaa.json", size=32, antialias="ssaa4", **common)
    assert run(big, output=tmp_path / "big", progress=False).exit_code == 0
    assert run(small, output=tmp_path / "ssaa", progress=False).exit_code == 0
    frames = lambda d: d / "sphere" / "frames"  # noqa: E731
    hdr_big = np.load(frames(tmp_path / "big") / "000000_hdr.npy")
    hdr = np.load(frames(tmp_path / "ssaa") / "000000_hdr.npy")
    want = aa.ssaa_resolve(hdr_big, 2)
    assert np.abs(hdr - want).max() <= 2e-3 * max(1.0, float(want.max()))  # fp16 HDR target
    depth_big = np.load(frames(tmp_path / "big") / "000000_depth.npy")
    assert np.array_equal(np.load(frames(tmp_path / "ssaa") / "000000_depth.npy"), depth_big[1::2, 1::2])
    s = RenderSettings()
    c_want = np.round(linear_to_srgb(tonemap(want, s.exposure, s.tonemap)) * 255)
    got = iio.imread(frames(tmp_path / "ssaa") / "000000_color.png").astype(np.float64)[..., :3]
    assert np.abs(got - c_want).max() <= 2
    c_big = iio.imread(frames(tmp_path / "big") / "000000_color.png").astype(np.float64)[..., :3]
    assert np.abs(c_big[1::2, 1::2] - got).max() > 20  # a real filter, not a subsample


def test_turning_the_environment_equals_turning_the_camera(models_dir, tmp_path):
    """A sphere symmetric about +Y under the sky turned by 90 degrees, seen from azimuth a, is the
    sphere under the unturned sky seen from azimuth a - 90 (the whole scene turned back)."""
    import trimesh
    from trimesh.visual import TextureVisuals
    from trimesh.visual.material import PBRMaterial

    from benzin.batch import run

    ball = trimesh.creation.uv_sphere(0.5, count=[16, 32])  # 32 segments: symmetric under 90-degree turns
    ball.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, [1, 0, 0]))  # poles on Y
    ball.visual = TextureVisuals(material=PBRMaterial(baseColorFactor=[230, 230, 230, 255], metallicFactor=1.0,
                                                      roughnessFactor=0.25))
    ball.export(tmp_path / "ball.glb")
    job = {"models": [str(tmp_path / "ball.glb")], "output": str(tmp_path / "out"), "size": 48,
           "cameras": {"type": "orbit", "views": 4, "elevations_deg": [0]}, "outputs": {"hdr": "npy"},
           "lighting": [{"env_rotation_deg": 0, "env": _sky()}, {"env_rotation_deg": 90, "env": _sky()}],
           "render": {"cube_size": 32}}
    assert run(job, progress=False).exit_code == 0
    f = lambda i: np.load(tmp_path / "out" / "ball" / "frames" / f"{i:06d}_hdr.npy")  # noqa: E731
    for v in range(4):
        turned, same_view, matching = f(4 + v), f(v), f((v - 1) % 4)
        err, other = np.abs(turned - matching).mean(), np.abs(turned - same_view).mean()
        assert err < 0.1 * other, (v, err, other)


def _sky():
    from benzin.render.api.default_scene import asset_path

    return str(asset_path("venice_sunset_1k.hdr"))


def test_intrinsics_match_the_rasterised_edges():
    """A quad spanning OpenCV pixels u in (20.3, 55.7), v in (5.3, 30.3) at 64x48 covers exactly the
    pixel centres inside: columns 21..55, rows 6..30. Off by half a pixel (cx = W/2) or a flipped
    axis moves an edge across a row or column of centres."""
    from benzin.batch.conventions import intrinsics
    from benzin.batch.frames import make_renderer, render_views
    from benzin.render.settings import RenderSettings
    from benzin.scene import ModelInstance, PerspectiveCamera, Transform, World
    from benzin.scene.model import Material, Primitive
    from benzin.scene.primitives import model_from_primitives

    size, z = (64, 48), 2.0
    cam = PerspectiveCamera(yfov=math.radians(50), aspect=64 / 48, znear=0.1)  # at the origin, looking down -Z
    K = intrinsics(cam, size)

    def at(u, v):  # OpenCV pixel -> world point at depth z (camera axes: x right, y up, -z forward)
        return [(u - K[0, 2]) / K[0, 0] * z, -(v - K[1, 2]) / K[1, 1] * z, -z]

    quad = np.array([at(20.3, 30.3), at(55.7, 30.3), at(55.7, 5.3), at(20.3, 5.3)], np.float32)  # CCW from +Z
    prim = Primitive(positions=quad, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32), material=0)
    world = World()
    world.create_entity(Transform(), ModelInstance(model_from_primitives([prim], [Material(double_sided=True)])))
    renderer = make_renderer(size, RenderSettings(background=(0.0, 0.0, 0.0)))
    [arrays] = list(render_views(renderer, world, [cam], ["hdr"]))
    covered = arrays["hdr"].sum(axis=-1) > 0
    want = np.zeros((48, 64), bool)
    want[6:31, 21:56] = True
    assert np.array_equal(covered, want), np.argwhere(covered != want)[:8]
    renderer.close()


def test_pose_draws_animated_models_at_the_given_time(models_dir, bt, tmp_path):
    """The quad slides 1 m along +X over one second; seen from 4 m, its image moves fx / 4 pixels."""
    from benzin.batch import run
    from benzin.batch.manifest import read_records

    quad = bt.animated_quad_gltf(tmp_path)
    cams = {"type": "list", "cameras": [{"eye": [0.5, 0, 4], "target": [0.5, 0, 0], "yfov_deg": 45}]}
    common = dict(models=[str(quad), str(models_dir / "box.glb")], size=48, cameras=cams, outputs={"hdr": "npy"},
                  lighting=[{"env": None}], render={"background": [0, 0, 0]})
    centroid = {}
    for t in (0.0, 1.0):
        out = tmp_path / f"t{t}"
        assert run(dict(common, output=str(out), pose={"time": t}), progress=False).exit_code == 0
        hdr = np.load(out / "slide" / "frames" / "000000_hdr.npy")
        centroid[t] = np.argwhere(hdr.sum(axis=-1) > 0)[:, 1].mean()
        doc = json.loads((out / "slide" / "cameras.json").read_text())
        assert doc["pose"] == {"animation": "slide", "index": 0, "time": t}
        assert json.loads((out / "box" / "cameras.json").read_text())["pose"] is None  # no animations: as loaded
    fx = 24 / math.tan(math.radians(22.5))
    assert centroid[1.0] - centroid[0.0] == pytest.approx(fx / 4, abs=0.75)
    res = run(dict(common, output=str(tmp_path / "walk"), pose={"animation": "walk", "time": 0.5}), progress=False)
    assert list(res.failed) == ["slide"] and "animation 'walk' not found" in res.failed["slide"]
    assert res.exit_code == 1 and [r["model"] for r in read_records(tmp_path / "walk" / "manifest.jsonl")
                                   if r["kind"] == "frame"] == ["box"]


@pytest.mark.parametrize("antialias", ["none", "ssaa4"])
def test_every_output_of_the_renderer_is_written(models_dir, bt, tmp_path, antialias):
    """One view of a labelled sphere with all twelve outputs: files decode to the declared dtypes and
    shapes, ids and depth agree with the coverage, anti-aliasing point-samples what is not colour."""
    import imageio.v3 as iio

    from benzin.batch import run
    from benzin.render.outputs import OUTPUTS

    formats = {n: OUTPUTS_FORMATS.get(n, "npy") for n in OUTPUTS}
    job = bt.write_job(models_dir, f"all-{antialias}.json", models=[{"path": "sphere.glb", "label": "ball"}],
                       cameras={"type": "orbit", "views": 1}, size=32, outputs=formats, antialias=antialias)
    out = tmp_path / f"all-{antialias}"
    assert run(job, output=out, progress=False).exit_code == 0
    frames = out / "sphere" / "frames"
    arrays = {n: np.load(frames / f"000000_{n}.npy") for n, f in formats.items() if f == "npy"}
    for n, a in arrays.items():
        assert a.dtype == np.dtype(OUTPUTS[n].dtype) and a.shape == OUTPUTS[n].shape(32, 32), n
    color = iio.imread(frames / "000000_color.png")
    assert color.shape == (32, 32, 3)  # opaque background: written as RGB
    covered = np.isfinite(arrays["depth"])
    assert 50 < covered.sum() < 32 * 32 - 50
    assert np.array_equal(arrays["instance"] > 0, covered) and np.array_equal(arrays["semantic"] == 1, covered)
    inner = covered.copy()  # pixels whose 3x3 neighbours are covered: the SSAA resolve's footprint (radius 1 pixel)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            inner &= np.roll(covered, (dy, dx), (0, 1))
    assert np.all(arrays["alpha"][inner] == 255) and np.all(arrays["alpha"][~covered] < 255)
    n = arrays["normal"][covered]
    assert np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=2e-3) and np.all(arrays["normal"][~covered] == 0)
    doc = json.loads((out / "sphere" / "cameras.json").read_text())
    assert doc["label"] == "ball" and doc["semantic_id"] == 1
    if antialias == "ssaa4":  # ids and depth are samples of the 64x64 render, never averages
        assert set(np.unique(arrays["instance"])) <= {0, int(arrays["instance"].max())}


OUTPUTS_FORMATS = {"color": "png", "hdr": "exr", "depth": "npy", "alpha": "npy", "instance": "npy",
                   "semantic": "npy", "normal": "npy", "albedo": "npy", "roughness": "npy", "metallic": "npy",
                   "range": "npy", "normal_camera": "npy"}
