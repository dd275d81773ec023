"""Fixtures of the batch tests: three small model files, the issue's small job, and its local run.

The small job is 3 models x 4 orbit views x 2 outputs (color PNG, HDR EXR) at 64x64 under the
bundled sky (cube maps at 32 to keep lavapipe fast). It is rendered once per session; the
determinism, resume and Ray tests compare their outputs with that run byte for byte.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import sys
from pathlib import Path

import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

SMALL_JOB = {
    "models": ["box.glb", "sphere.glb", "helmet.glb"], "output": "out", "size": 64,
    "cameras": {"type": "orbit", "views": 4, "elevations_deg": [20]},
    "outputs": {"color": "png", "hdr": "exr"}, "render": {"cube_size": 32}, "pipeline": {"encoders": 2},
}


def _glb(mesh, color, path):
    from trimesh.visual import TextureVisuals
    from trimesh.visual.material import PBRMaterial

    mesh.visual = TextureVisuals(material=PBRMaterial(baseColorFactor=color, metallicFactor=0.0, roughnessFactor=0.6))
    mesh.export(path)


@pytest.fixture(scope="session")
def models_dir(tmp_path_factory):
    import trimesh

    from benzin.render.default_scene import asset_path

    d = tmp_path_factory.mktemp("batch-models")
    _glb(trimesh.creation.box((1.0, 0.6, 0.4)), [200, 80, 40, 255], d / "box.glb")
    _glb(trimesh.creation.icosphere(2, 0.5), [60, 120, 220, 255], d / "sphere.glb")
    shutil.copy(asset_path("DamagedHelmet.glb"), d / "helmet.glb")
    (d / "broken.glb").write_bytes(b"glTF\x02\x00\x00\x00 this is not a GLB")
    return d


def write_job(folder: Path, name="job.json", **changes) -> Path:
    job = {**SMALL_JOB, **changes}
    path = Path(folder) / name
    path.write_text(json.dumps(job))
    return path


@pytest.fixture(scope="session")
def small_job(models_dir):
    return write_job(models_dir)


def tree_hashes(out: Path) -> dict:
    """{path: sha256} of every model file a run wrote (frames and cameras.json; not the logs)."""
    out = Path(out)
    skip = {"manifest.jsonl", "job.json"}
    return {p.relative_to(out).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(out.rglob("*")) if p.is_file() and p.name not in skip and "_shards" not in p.parts}


def frame_records(out: Path) -> list:
    from benzin.batch.manifest import read_records

    return [r for r in read_records(Path(out) / "manifest.jsonl") if r["kind"] == "frame"]


def check_complete(out: Path, frames: int = 12, outputs=("color", "hdr")) -> None:
    """Every frame exactly once in the manifest, every file there with the logged size and hash."""
    recs = frame_records(out)
    keys = [r["frame"] for r in recs]
    assert len(keys) == len(set(keys)) == frames, sorted(keys)
    for r in recs:
        assert set(r["files"]) == set(outputs)
        for f in r["files"].values():
            data = (Path(out) / f["path"]).read_bytes()
            assert len(data) == f["bytes"] and hashlib.sha256(data).hexdigest() == f["sha256"], f["path"]
    assert not list(Path(out).rglob("*.tmp")), "temp files left behind"


@pytest.fixture(scope="session")
def local_run(small_job, tmp_path_factory):
    """The small job rendered once in this process: (output folder, Result)."""
    from benzin.batch import run

    out = tmp_path_factory.mktemp("batch-local") / "out"
    res = run(small_job, output=out, progress=False)
    return out, res


_THIS_MODULE = sys.modules[__name__]


@pytest.fixture(scope="session")
def bt():
    """This module's helpers (write_job, tree_hashes, check_complete, frame_records)."""
    return _THIS_MODULE
