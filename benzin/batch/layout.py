"""Where a batch writes, and the per-model documents (cameras.json, BOP-style files)::

    OUT/job.json                 the job's fingerprint: a resume must match it
    OUT/manifest.jsonl           finished frames, models and failures (manifest.py)
    OUT/_shards/MODEL.jsonl      per-shard logs on Ray, until the driver merges them
    OUT/MODEL/cameras.json       intrinsics + extrinsics (OpenCV and glTF) of every view, the lightings
    OUT/MODEL/frames/000042_color.png   frame 42 = lighting l, view v with 42 = l * views + v
    OUT/MODEL/scene_camera.json, scene_gt.json   with "layout": {"bop": true}
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import ConfigError, OutputError
from .conventions import intrinsics, opencv_extrinsics, record
from .lighting import describe, job_relative
from .models import semantic_ids
from .schema import where
from .world import pose_record
from .writers import write_json

LAYOUT_VERSION = "benzin-batch/1"


def manifest_path(job) -> Path:
    return job.output / "manifest.jsonl"


def shard_log(job, key: str) -> Path:
    return job.output / "_shards" / f"{key}.jsonl"


def model_dir(job, key: str) -> Path:
    return job.output / key


def frame_key(key: str, index: int) -> str:
    return f"{key}/{index:06d}"


def frame_file(job, key: str, index: int, spec) -> Path:
    return model_dir(job, key) / "frames" / f"{index:06d}_{spec.name}{spec.extension}"


def relative(job, path: Path) -> str:
    return Path(path).relative_to(job.output).as_posix()


def prepare(job, resume: bool) -> None:
    """Create the output folder and record the job; refuse to mix two jobs in one folder."""
    out = job.output
    stamp = out / "job.json"
    fingerprint = {"layout": LAYOUT_VERSION, "sha256": job.fingerprint_hash(), "job": job.fingerprint()}
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{job.source}: {where('output')}: cannot create {out}: {exc.strerror or exc}") from None
    if stamp.exists():
        try:
            old = json.loads(stamp.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ConfigError(f"{stamp}: unreadable ({exc}); it is not a batch output folder") from None
        if not resume:
            raise ConfigError(f"{job.source}: {where('output')}: {out} already holds a batch; "
                              f"pass --resume to finish it, or choose another folder")
        if old.get("sha256") != fingerprint["sha256"]:
            changed = sorted(k for k in fingerprint["job"] if old.get("job", {}).get(k) != fingerprint["job"][k])
            raise ConfigError(f"{job.source}: {out} was written by a different job (changed: {', '.join(changed)}); "
                              f"resume with the job that made it, or choose another folder")
        return
    if any(out.iterdir()):
        raise ConfigError(f"{job.source}: {where('output')}: {out} is not empty and holds no batch; "
                          f"choose an empty folder")
    try:
        write_json(stamp, fingerprint, job.fsync, indent=1)  # also proves the folder is writable
    except OSError as exc:
        raise ConfigError(f"{job.source}: {where('output')}: cannot write to {out}: {exc.strerror or exc}") from None


def cameras_document(job, entry, cameras, variants, warnings=(), model=None) -> dict:
    """cameras.json: conventions, every view's camera, the lightings, and the frame -> files table."""
    views = []
    for v, (cam, info) in enumerate(cameras):
        views.append({"view": v, **info, **record(cam, job.size)})
    frames = []
    for l in range(len(variants)):
        for v in range(len(cameras)):
            i = l * len(cameras) + v
            frames.append({"index": i, "view": v, "lighting": l,
                           "files": {o.name: f"frames/{i:06d}_{o.name}{o.extension}" for o in job.outputs}})
    return {
        "layout": LAYOUT_VERSION, "model": entry.key, "file": job_relative(entry.path, job.base_dir),
        "label": entry.label, "semantic_id": semantic_ids(job.models).get(entry.label),
        "width": job.size[0], "height": job.size[1], "antialias": job.antialias,
        "warnings": list(warnings),  # what the loader noted about the file (skipped extensions, ...)
        "pose": None if model is None else pose_record(model, job.pose),
        "units": "metres, in the model file's coordinates (glTF scene root)",
        "conventions": {
            "opencv": "x right, y down, z forward; x_cam = R @ x_world + t; pixel (0, 0) is the centre of the "
                      "top-left pixel; K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]",
            "gltf": "matrix = the camera node's world matrix (world_from_camera, column-major as in a glTF node), "
                    "camera looks down -z with +y up; camera = the glTF cameras[] entry",
        },
        "lightings": [describe(v, job.base_dir) for v in variants],
        "views": views, "frames": frames,
    }


def bop_documents(job, entry, cameras, variants) -> tuple:
    """BOP-style scene_camera.json and scene_gt.json (millimetres; perspective views only)."""
    depth = next((o for o in job.outputs if o.name == "depth"), None)
    depth_scale = depth.scale * 1000.0 if depth is not None and depth.scale else 1.0
    scene_camera, scene_gt = {}, {}
    for l in range(len(variants)):
        for v, (cam, _) in enumerate(cameras):
            K = intrinsics(cam, job.size)
            if K is None:
                continue
            R, t = opencv_extrinsics(cam)
            i = str(l * len(cameras) + v)
            r, tm = R.reshape(-1).tolist(), (t * 1000.0).tolist()
            scene_camera[i] = {"cam_K": K.reshape(-1).tolist(), "cam_R_w2c": r, "cam_t_w2c": tm,
                               "depth_scale": depth_scale}
            scene_gt[i] = [{"obj_id": entry.index + 1, "cam_R_m2c": r, "cam_t_m2c": tm}]  # model frame = world
    return scene_camera, scene_gt


def write_model_documents(job, entry, cameras, variants, model=None) -> None:
    folder = model_dir(job, entry.key)
    try:
        (folder / "frames").mkdir(parents=True, exist_ok=True)
        doc = cameras_document(job, entry, cameras, variants, getattr(model, "warnings", ()), model)
        write_json(folder / "cameras.json", doc, job.fsync)
        if job.bop:
            scene_camera, scene_gt = bop_documents(job, entry, cameras, variants)
            write_json(folder / "scene_camera.json", scene_camera, job.fsync)
            write_json(folder / "scene_gt.json", scene_gt, job.fsync)
    except OSError as exc:
        raise OutputError(f"cannot write {folder}: {exc.strerror or exc}") from None
