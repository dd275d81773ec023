"""The manifest: a JSONL log, one line per finished frame (its files, sizes, SHA-256), model or failure.

Lines are appended and fsync'd after the files they name were renamed into place, so a line
means "these files are complete". A line torn by a crash is cut off when the log is opened again.
Kinds::

    {"kind": "frame", "frame": "Box/000003", "model": "Box", "index": 3, "view": 3, "lighting": 0,
     "files": {"color": {"path": "Box/frames/000003_color.png", "bytes": 1234, "sha256": "..."}}}
    {"kind": "model", "model": "Box", "frames": 12}              every frame of the model is done
    {"kind": "failed", "model": "Bad", "stage": "load", "error": "AssetError: ..."}

On Ray each shard appends to its own log under ``_shards/`` and the driver merges it into the main
one, dropping frames it already has, so the merged log holds every frame once.
"""

from __future__ import annotations

import json
import os
import queue
import threading
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError, OutputError


class Manifest:
    """An append-only JSONL file; ``append`` writes whole lines and fsyncs once per call."""

    def __init__(self, path, fsync: bool = True):
        self.path = Path(path)
        self.fsync = fsync
        self.path.parent.mkdir(parents=True, exist_ok=True)
        _cut_torn_tail(self.path)
        self._f = open(self.path, "ab")

    def append(self, records) -> None:
        if not records:
            return
        self._f.write(b"".join((json.dumps(r, sort_keys=True) + "\n").encode() for r in records))
        self._f.flush()
        if self.fsync:
            os.fsync(self._f.fileno())

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class LogWriter(threading.Thread):
    """Appends to a Manifest on its own thread, so the renderer never waits for an fsync.

    Batches ``put`` in order are written in order; whatever queued up while an fsync ran is
    written with one fsync (group commit). ``close`` waits for the queue and re-raises an error.
    """

    def __init__(self, log: Manifest):
        super().__init__(name="benzin-batch-manifest", daemon=True)
        self.log, self.error = log, None
        self._queue = queue.SimpleQueue()

    def put(self, records) -> None:
        if records:
            self._queue.put(list(records))

    def run(self):
        done = False
        while not done:
            batch = []
            item = self._queue.get()
            while True:
                if item is None:
                    done = True
                    break
                batch += item
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    break
            if batch and self.error is None:
                try:
                    self.log.append(batch)
                except BaseException as exc:  # noqa: BLE001 - handed to the thread that closes
                    self.error = exc

    def close(self) -> None:
        self._queue.put(None)
        self.join()
        if self.error is not None:
            raise OutputError(f"cannot append to {self.log.path}: {self.error}") from self.error


def _cut_torn_tail(path: Path) -> None:
    if not path.exists() or path.stat().st_size == 0:
        return
    with open(path, "rb+") as f:
        data = f.read()
        if not data.endswith(b"\n"):
            f.truncate(data.rfind(b"\n") + 1)


def read_records(path) -> list:
    """The records of a log; a torn last line is ignored, a broken line before it is an error."""
    path = Path(path)
    if not path.exists():
        return []
    lines = path.read_bytes().split(b"\n")
    out = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            out.append(json.loads(line))
        except (json.JSONDecodeError, UnicodeDecodeError):
            if n == len(lines):  # the last line without its newline: a write cut by a crash
                break
            raise ConfigError(f"{path}:{n}: not a manifest line (the file is damaged)") from None
    return out


@dataclass
class State:
    """What a folder already holds: finished frames (files checked), finished and failed models."""

    frames: dict = field(default_factory=dict)  # frame key -> record
    models: dict = field(default_factory=dict)  # model key -> record (all frames done)
    failed: dict = field(default_factory=dict)  # model key -> error (from the last attempt)

    def model_complete(self, key: str) -> bool:
        rec = self.models.get(key)
        return rec is not None and all(f"{key}/{i:06d}" in self.frames for i in range(rec["frames"]))

    def add(self, rec: dict, root: Path, verify: bool = False) -> bool:
        """Take one record; a frame whose files are missing, short (or, with ``verify``, differ) is not taken."""
        kind = rec.get("kind")
        if kind == "frame":
            if not files_intact(rec, root, verify):
                return False
            self.frames[rec["frame"]] = rec
            self.failed.pop(rec["model"], None)
        elif kind == "model":
            self.models[rec["model"]] = rec
            self.failed.pop(rec["model"], None)
        elif kind == "failed":
            self.failed[rec["model"]] = rec.get("error", "")
        return True


def files_intact(rec: dict, root: Path, verify: bool = False) -> bool:
    import hashlib

    for f in rec.get("files", {}).values():
        p = root / f["path"]
        try:
            if p.stat().st_size != f["bytes"]:
                return False
            if verify and hashlib.sha256(p.read_bytes()).hexdigest() != f["sha256"]:
                return False
        except OSError:
            return False
    return True


def shard_logs(root: Path) -> list:
    return sorted((Path(root) / "_shards").glob("*.jsonl"))


def load_state(root, verify: bool = False, logs=None) -> State:
    """The state of an output folder from its main log and any shard logs not merged yet."""
    root = Path(root)
    state = State()
    for log in logs if logs is not None else [root / "manifest.jsonl", *shard_logs(root)]:
        for rec in read_records(log):
            state.add(rec, root, verify)
    return state


def merge(main: Manifest, log: Path, have: set) -> list:
    """Append the records of the shard log ``log`` that ``main`` lacks and delete it; the new records."""
    new = []
    for rec in read_records(log):
        if rec.get("kind") == "frame":
            if rec["frame"] in have:
                continue
            have.add(rec["frame"])
        new.append(rec)
    main.append(new)  # fsync'd before the shard log goes: a crash in between only repeats lines we drop
    Path(log).unlink(missing_ok=True)
    return new


def fold_shards(root, fsync: bool = True) -> int:
    """Merge every shard log left in ``root/_shards`` into the main log (after a driver crash)."""
    root = Path(root)
    logs = shard_logs(root)
    if not logs:
        return 0
    have = {r["frame"] for r in read_records(root / "manifest.jsonl") if r.get("kind") == "frame"}
    with Manifest(root / "manifest.jsonl", fsync) as main:
        return sum(len(merge(main, log, have)) for log in logs)
