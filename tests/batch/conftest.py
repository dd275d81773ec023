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

    from benzin.render.api.default_scene import asset_path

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


def animated_quad_gltf(folder: Path) -> Path:
    """A 1 m quad facing +Z whose node slides from x = 0 (t = 0) to x = 1 (t = 1): animation "slide"."""
    import base64

    import numpy as np

    pos = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0.5, 0.5, 0], [-0.5, 0.5, 0]], np.float32).tobytes()
    idx = np.array([0, 1, 2, 0, 2, 3], np.uint16).tobytes()
    times = np.array([0.0, 1.0], np.float32).tobytes()
    moves = np.array([[0, 0, 0], [1, 0, 0]], np.float32).tobytes()
    blob = pos + idx + times + moves
    views = [(0, len(pos)), (len(pos), len(idx)), (len(pos) + len(idx), len(times)),
             (len(pos) + len(idx) + len(times), len(moves))]
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
           "materials": [{"doubleSided": True, "pbrMetallicRoughness": {"metallicFactor": 0.0}}],
           "accessors": [
               {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0],
                "max": [0.5, 0.5, 0]},
               {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"},
               {"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0.0], "max": [1.0]},
               {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}],
           "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
           "buffers": [{"byteLength": len(blob),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
           "animations": [{"name": "slide", "samplers": [{"input": 2, "output": 3, "interpolation": "LINEAR"}],
                           "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]}
    path = Path(folder) / "slide.gltf"
    path.write_text(json.dumps(doc))
    return path
