"""A batch job: the validated, resolved form of a job file (see docs/batch.md for the format).

``load_job(path)`` / ``parse_job(data, base_dir)`` check the schema (``schema.py``), then what a
schema cannot say (model files exist, globs match, lighting files parse, ranges are ordered, the
output folder can be written), each failure one ConfigError naming the JSON path. Nothing is
left on disk by it.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError
from .models import ModelEntry, resolve_models
from .outputs import OUTPUTS, OutputSpec
from .schema import RENDER_KEYS, fail, validate, where

DEFAULT_YFOV_DEG = 45.0
DEFAULT_DEPTH_SCALE = 0.001  # depth as png16: millimetres (max 65.5 m)


@dataclass(frozen=True)
class CameraSpec:
    type: str  # orbit | random | list | file
    views: int = 8  # orbit: views per elevation
    elevations_deg: tuple = (20.0,)
    azimuth_offset_deg: float = 0.0
    count: int = 8  # random
    seed: int = 0
    hemisphere: bool = False
    distance: tuple = (1.0, 1.0)  # times the distance at which the bounding sphere just fills the view
    yfov_deg: float = DEFAULT_YFOV_DEG
    cameras: tuple = ()  # list: dicts with eye, target, up, yfov_deg

    def fixed_count(self):
        """Views per model when it does not depend on the file (None for "file")."""
        return {"orbit": self.views * len(self.elevations_deg), "random": self.count,
                "list": len(self.cameras)}.get(self.type)


@dataclass(frozen=True)
class Variant:
    """One lighting of the model: an environment (rotated and scaled) and/or a setup file's lights."""

    name: str = ""
    env: str | None = None
    env_intensity: float = 1.0
    env_rotation_deg: float = 0.0
    setup: str | None = None
    exposure: float | None = None


@dataclass(frozen=True)
class RandomLighting:
    count: int
    seed: int = 0
    envs: tuple = ()
    setups: tuple = ()
    env_rotation_deg: tuple = (0.0, 360.0)
    env_intensity: tuple = (1.0, 1.0)
    exposure: tuple | None = None


@dataclass(frozen=True)
class PoseSpec:
    """Models with glTF animations are drawn posed at ``time`` seconds of ``animation`` (name or index)."""

    time: float
    animation: str | int | None = None  # None: the file's first animation


@dataclass(frozen=True)
class Pipeline:
    encoders: int = 0  # image-encoding threads (0: the machine's cores less one, at least 1)
    prefetch: int = 1  # models loaded ahead of the one rendering
    in_flight: int = 0  # frames queued for encoding (0: 2 x encoders)


@dataclass(frozen=True)
class Cluster:
    workers: int | None = None  # None: as many as the cluster's GPUs (or CPUs / num_cpus)
    num_cpus: float = 1.0  # per worker on a CPU-only cluster
    num_gpus: float = 1.0  # per worker when the cluster has GPUs
    max_retries: int = 2  # a shard whose worker dies is retried this often on another worker


@dataclass(frozen=True)
class Job:
    source: str
    base_dir: Path
    name: str
    models: tuple  # ModelEntry
    output: Path
    size: tuple
    antialias: str
    cameras: CameraSpec
    lighting: tuple | RandomLighting  # tuple of Variant, or a random generator
    outputs: tuple  # OutputSpec
    render: dict = field(default_factory=dict)
    pose: PoseSpec | None = None
    bop: bool = False
    seed: int = 0
    fsync: bool = True
    pipeline: Pipeline = Pipeline()
    cluster: Cluster = Cluster()

    def model(self, key: str) -> ModelEntry:
        for m in self.models:
            if m.key == key:
                return m
        raise KeyError(key)

    def fingerprint(self) -> dict:
        """What decides the files: a resumed job must match it (pipeline, cluster and fsync do not)."""
        def rel(p):
            try:
                return os.path.relpath(p, self.base_dir)
            except ValueError:
                return str(p)

        def rel_all(obj):  # lighting files: relative, so that moving the whole dataset keeps the fingerprint
            if isinstance(obj, dict):
                return {k: rel_all(v) for k, v in obj.items()}
            if isinstance(obj, list):
                return [rel_all(v) for v in obj]
            return rel(obj) if isinstance(obj, str) and os.path.isabs(obj) else obj

        return {"models": [[m.key, rel(m.path), m.label, m.scene] for m in self.models],
                "size": list(self.size), "antialias": self.antialias, "cameras": _plain(self.cameras),
                "lighting": rel_all(_plain(self.lighting)), "outputs": [_plain(o) for o in self.outputs],
                "render": self.render, "pose": _plain(self.pose), "bop": self.bop, "seed": self.seed}

    def fingerprint_hash(self) -> str:
        return hashlib.sha256(json.dumps(self.fingerprint(), sort_keys=True).encode()).hexdigest()


def _plain(obj):
    if isinstance(obj, tuple):
        return [_plain(o) for o in obj]
    if hasattr(obj, "__dataclass_fields__"):
        return {k: _plain(getattr(obj, k)) for k in obj.__dataclass_fields__}
    return obj


def load_job(path, output=None) -> Job:
    """Read and validate a job file; ``output`` overrides its output folder."""
    from ..render.api.setup_file import read_json_file

    path = Path(path)
    data = read_json_file(path, "job file")
    if output is not None and isinstance(data, dict):
        data = {**data, "output": str(Path(output).resolve())}
    return parse_job(data, path.resolve().parent, str(path))


def _file(value, base: Path, source: str, path: str, what: str) -> str:
    p = Path(value).expanduser()
    p = p if p.is_absolute() else base / p
    if not p.is_file():
        fail(source, path, f"{what} {p} not found")
    return str(p.resolve())


def _ordered(rng, source, path):
    if rng[0] > rng[1]:
        fail(source, path, f"range {list(rng)} must be [low, high] with low <= high")
    return (float(rng[0]), float(rng[1]))


def _setup(value, base, source, path):
    from ..render.api.setup_file import load_setup

    p = _file(value, base, source, path, "setup file")
    try:
        load_setup(p)
    except ConfigError as exc:
        fail(source, path, str(exc))
    return p


def _cameras(data: dict, source: str) -> CameraSpec:
    c = dict(data)
    kind = c.pop("type")
    if "elevations_deg" in c:
        c["elevations_deg"] = tuple(float(e) for e in c["elevations_deg"])
    if "distance" in c:
        d = c["distance"]
        d = d if isinstance(d, list) else [d, d]
        c["distance"] = _ordered(d, source, where("cameras", "distance"))
    if "cameras" in c:
        for i, cam in enumerate(c["cameras"]):
            eye, target = cam["eye"], cam["target"]
            if eye == target:
                fail(source, where("cameras", "cameras", i), "eye and target must differ")
        c["cameras"] = tuple(dict(cam) for cam in c["cameras"])
    return CameraSpec(type=kind, **c)


def _lighting(data, base, source):
    if data is None:
        from ..render.api.default_scene import asset_path

        return (Variant(name="default", env=str(asset_path("venice_sunset_1k.hdr"))),)
    if isinstance(data, dict):
        r = dict(data["random"])
        p = ("lighting", "random")
        r["envs"] = tuple(None if e is None else _file(e, base, source, where(*p, "envs", i), "environment")
                          for i, e in enumerate(r.get("envs", ())))
        r["setups"] = tuple(_setup(s, base, source, where(*p, "setups", i)) for i, s in enumerate(r.get("setups", ())))
        if not r["envs"] and not r["setups"]:
            fail(source, where(*p), "give 'envs' (HDR files, null for none) and/or 'setups' (setup files)")
        for k in ("env_rotation_deg", "env_intensity", "exposure"):
            if k in r:
                r[k] = _ordered(r[k], source, where(*p, k))
        if r.get("env_intensity", (0, 0))[0] < 0:
            fail(source, where(*p, "env_intensity"), "intensities must be >= 0")
        return RandomLighting(**r)
    out = []
    for i, v in enumerate(data):
        v = dict(v)
        if v.get("env") is not None:
            v["env"] = _file(v["env"], base, source, where("lighting", i, "env"), "environment")
        if "setup" in v:
            v["setup"] = _setup(v["setup"], base, source, where("lighting", i, "setup"))
        v.setdefault("name", f"lighting{i}")
        out.append(Variant(**v))
    return tuple(out)


def _outputs(data, source) -> tuple:
    items = {n: OUTPUTS[n].formats[0] for n in data} if isinstance(data, list) else data
    out = []
    for name, spec in items.items():
        spec = {"format": spec} if isinstance(spec, str) else dict(spec)
        if name == "depth" and spec["format"] == "png16":
            spec.setdefault("scale", DEFAULT_DEPTH_SCALE)
        elif "scale" in spec:
            fail(source, where("outputs", name, "scale"), "scale applies to depth written as png16 only")
        if "compression" in spec and spec["format"] not in ("png", "npz"):
            fail(source, where("outputs", name, "compression"), "compression applies to png and npz only")
        out.append(OutputSpec(name=name, **spec))
    return tuple(out)


def _render(data: dict, source: str) -> dict:
    from ..render.settings import RenderSettings

    block = {k: (tuple(v) if isinstance(v, list) else v) for k, v in data.items() if k in RENDER_KEYS}
    try:
        RenderSettings(**block).validated()
    except ConfigError as exc:
        fail(source, where("render"), str(exc))
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in block.items()}


def check_output_folder(out: Path, source: str) -> None:
    """Refuse an output folder that cannot be written, leaving nothing behind."""
    p = out
    while not p.exists():
        if p.parent == p:
            break
        p = p.parent
    if p != out and not p.is_dir():
        fail(source, where("output"), f"cannot create {out}: {p} is not a folder")
    if p == out and not out.is_dir():
        fail(source, where("output"), f"{out} exists and is not a folder")
    try:  # os.access says yes to root everywhere: try it (a temp folder, removed at once)
        os.rmdir(tempfile.mkdtemp(prefix=".benzin-probe-", dir=p))
    except OSError as exc:
        fail(source, where("output"), f"cannot write to {p}: {exc.strerror or exc}")


def parse_job(data, base_dir, source: str = "<job>") -> Job:
    validate(data, source)
    base = Path(base_dir).resolve()
    size = data.get("size", [512, 512])
    size = (size, size) if isinstance(size, int) else tuple(size)
    if max(size) > 16384:
        fail(source, where("size"), f"{size[0]}x{size[1]} is larger than 16384 on a side")
    out = Path(data["output"]).expanduser()
    out = out if out.is_absolute() else base / out
    check_output_folder(out, source)
    return Job(
        source=source, base_dir=base, name=data.get("name") or Path(source).stem,
        models=resolve_models(data["models"], base, source), output=out, size=size,
        antialias=data.get("antialias", "none"),
        cameras=_cameras(data.get("cameras", {"type": "orbit"}), source),
        lighting=_lighting(data.get("lighting"), base, source),
        outputs=_outputs(data.get("outputs", ["color"]), source),
        render=_render(data.get("render", {}), source), bop=data.get("layout", {}).get("bop", False),
        pose=PoseSpec(float(data["pose"]["time"]), data["pose"].get("animation")) if "pose" in data else None,
        seed=data.get("seed", 0), fsync=data.get("fsync", True),
        pipeline=Pipeline(**data.get("pipeline", {})), cluster=Cluster(**data.get("cluster", {})))
