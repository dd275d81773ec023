"""Which model files a job names: files, glob patterns and folders, resolved in a fixed order.

Each model gets a key, the name of its output folder: the file's stem, made unique by a hash of its
path when two files share a stem (so adding a model never renames another one's folder). Paths
are relative to the job file's folder.
"""

from __future__ import annotations

import glob
import os
import re
import zlib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from ..scene import GLTF_EXTENSIONS, MESH_EXTENSIONS
from .schema import fail, where

MODEL_EXTENSIONS = GLTF_EXTENSIONS + MESH_EXTENSIONS


@dataclass(frozen=True)
class ModelEntry:
    key: str  # unique; the model's output folder name
    path: Path  # absolute
    index: int  # position in the job (BOP obj_id = index + 1)
    label: str | None = None  # semantic label (for the semantic output)
    scene: int | None = None  # glTF scene index (None: the file's default scene)


def _is_model(p: Path) -> bool:
    return p.is_file() and p.suffix.lower() in MODEL_EXTENSIONS


def _expand(text: str, base: Path, source: str, path: str) -> list:
    p = Path(text).expanduser()
    p = p if p.is_absolute() else base / p
    if any(c in text for c in "*?["):
        found = sorted(Path(m) for m in glob.glob(str(p), recursive=True))
        files = [f for f in found if _is_model(f)]
        if not files:
            fail(source, path, f"{text!r} matches no model files ({', '.join(MODEL_EXTENSIONS)})")
        return files
    if p.is_dir():
        files = sorted(f for f in p.iterdir() if _is_model(f))
        if not files:
            fail(source, path, f"folder {p} holds no model files ({', '.join(MODEL_EXTENSIONS)}); "
                               f"use a glob such as '{text.rstrip('/')}/**/*.glb' to search below it")
        return files
    if not p.exists():
        fail(source, path, f"model file {p} not found")
    if p.suffix.lower() not in MODEL_EXTENSIONS:
        fail(source, path, f"{p}: not a model file; supported: {', '.join(MODEL_EXTENSIONS)}")
    return [p]


def _safe(stem: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", stem).strip("._") or "model"


def resolve_models(items: list, base: Path, source: str) -> tuple:
    """ModelEntry per model file, in job order (a glob's or folder's files sorted by path)."""
    found = []  # (path, name, label, scene)
    seen = set()
    for i, item in enumerate(items):
        spec = item if isinstance(item, dict) else {"path": item}
        path = where("models", i) + (".path" if isinstance(item, dict) else "")
        files = _expand(spec["path"], base, source, path)
        if spec.get("name") and len(files) != 1:
            fail(source, where("models", i, "name"),
                 f"a name needs a single file, but {spec['path']!r} matches {len(files)}")
        for f in files:
            f = f.resolve()
            if f not in seen:
                seen.add(f)
                found.append((f, spec.get("name"), spec.get("label"), spec.get("scene")))
    stems = Counter(name or _safe(f.stem) for f, name, _, _ in found)
    entries, keys = [], set()
    for index, (f, name, label, scene) in enumerate(found):
        key = name or _safe(f.stem)
        if stems[key] > 1 and not name:
            # relative to the job's folder, so moving the whole dataset keeps the keys
            key = f"{key}-{zlib.crc32(os.path.relpath(f, base).encode()):08x}"
        if key in keys:
            fail(source, where("models"), f"two models would write to the folder {key!r}; give them distinct names")
        keys.add(key)
        entries.append(ModelEntry(key, f, index, label, scene))
    return tuple(entries)


def semantic_ids(entries) -> dict:
    """{label: id} for the job's model labels, ids 1.. in sorted label order: the same in every shard."""
    return {label: i + 1 for i, label in enumerate(sorted({e.label for e in entries if e.label}))}
