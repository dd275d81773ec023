"""The local runner: one GPU, models loaded ahead on a thread, frames encoded on a thread pool.

Per model: the loader thread parses the file and makes its cameras and lightings while the GPU
renders the previous model; the main thread composes the World per lighting, renders each view
through ``frames.render_views`` and hands the arrays to the encoder pool; finished frames go to the
manifest in frame order (a bounded queue of frames in flight keeps memory flat). A model that fails
to load or render is logged as failed and the batch goes on (``fail_fast`` stops it).
"""

from __future__ import annotations

import gc
import os
import queue
import threading
import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

from ..errors import DeviceLostError, OutputError
from . import layout
from .cameras import make_cameras
from .frames import check_outputs, make_renderer, render_views, set_settings
from .interrupt import Stop
from .lighting import variants_for
from .manifest import LogWriter
from .models import semantic_ids
from .plan import lighting_count
from .progress import Progress
from .world import compose, placed
from .writers import clean_temp_files, encode, write_atomic


@dataclass
class Result:
    frames_total: int = 0
    frames_rendered: int = 0  # by this run
    frames_skipped: int = 0  # already finished (resume)
    models_done: int = 0
    failed: dict = field(default_factory=dict)  # model key -> "stage: error"
    signal: int | None = None  # the signal that stopped the run
    stopped: bool = False  # stopped early (a signal, or --fail-fast after a failure)
    retries: int = 0  # Ray: shards run again after their worker died
    seconds: float = 0.0

    @property
    def status(self) -> str:
        if self.signal is not None:
            return "interrupted"
        if self.failed:
            return "failed"
        return "stopped" if self.stopped else "complete"

    @property
    def exit_code(self) -> int:
        """0 complete, 1 finished with failed models, 128 + signal when a signal stopped it."""
        if self.signal is not None:
            return 128 + int(self.signal)
        return 1 if self.failed or self.stopped else 0

    @property
    def frames_per_s(self) -> float:
        return self.frames_rendered / self.seconds if self.seconds > 0 else 0.0

    def to_dict(self) -> dict:
        return {"status": self.status, "frames_total": self.frames_total, "frames_rendered": self.frames_rendered,
                "frames_skipped": self.frames_skipped, "models_done": self.models_done, "failed": dict(self.failed),
                "retries": self.retries, "seconds": round(self.seconds, 3), "frames_per_s": round(self.frames_per_s, 3)}


@dataclass
class Loaded:
    entry: object
    model: object = None
    cameras: list = None
    variants: tuple = None
    error: str | None = None


def _error_text(exc) -> str:
    return f"{type(exc).__name__}: {exc}"


class _Loader(threading.Thread):
    """Loads models ahead into a bounded queue (``prefetch`` models), CPU only."""

    def __init__(self, job, entries, prefetch: int):
        super().__init__(name="benzin-batch-loader", daemon=True)
        self.job, self.entries = job, list(entries)
        self.queue = queue.Queue(maxsize=max(1, prefetch))
        self.done = threading.Event()

    def _put(self, item) -> bool:
        while not self.done.is_set():
            try:
                self.queue.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def run(self):
        from ..scene import load_model

        job = self.job
        for entry in self.entries:
            if self.done.is_set():
                return
            try:
                model = load_model(entry.path, scene=entry.scene)
                item = Loaded(entry, model, make_cameras(job.cameras, entry.key, model, job.size, job.seed, entry.path),
                              variants_for(job, entry.key))
            except Exception as exc:  # any broken file (a parser library's own error too) fails that model only
                item = Loaded(entry, error=_error_text(exc))
            if not self._put(item):
                return
        self._put(None)

    def items(self):
        while True:
            item = self.queue.get()
            if item is None:
                return
            yield item

    def close(self):
        self.done.set()


def _write_frame(job, key: str, index: int, arrays: dict) -> dict:
    files = {}
    for spec in job.outputs:
        path = layout.frame_file(job, key, index, spec)
        try:
            nbytes, sha = write_atomic(path, encode(spec, arrays[spec.name]), job.fsync)
        except OSError as exc:
            raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
        files[spec.name] = {"path": layout.relative(job, path), "bytes": nbytes, "sha256": sha}
    return files


class Session:
    """Renders models of one job into one manifest; keeps its renderer between calls (Ray shards)."""

    def __init__(self, job, device=None):
        self.job = job
        self.device = device
        self.renderer = None
        self.names = tuple(o.name for o in job.outputs)
        self.color_bits = next((o.bits for o in job.outputs if o.name == "color"), 8)
        self._keep = None  # the last World, alive until the next is drawn (the renderer keys worlds by id)
        check_outputs(self.names)

    def _renderer(self, settings):
        if self.renderer is None:
            self.renderer = make_renderer(self.job.size, settings, self.job.antialias, self.device)
        else:
            set_settings(self.renderer, settings)
        return self.renderer

    def render_models(self, entries, log, state, stop: Stop, fail_fast=False, progress=False) -> Result:
        """Render every unfinished frame of ``entries``; records go to ``log`` (a Manifest)."""
        job = self.job
        t0 = time.perf_counter()
        res = Result()
        todo = []
        for e in entries:
            if state.model_complete(e.key):
                n = state.models[e.key]["frames"]
                res.frames_total += n
                res.frames_skipped += n
                res.models_done += 1
            else:
                todo.append(e)
        fixed = job.cameras.fixed_count()  # None for the files' own cameras: counted as each model loads
        ahead = fixed * lighting_count(job) * len(todo) if fixed is not None else 0
        bar = Progress(res.frames_total + ahead, res.frames_skipped, progress, job.name)
        encoders = job.pipeline.encoders or max(1, (os.cpu_count() or 2) - 1)
        self._pending = deque()
        self._limit = job.pipeline.in_flight or 2 * encoders
        self._writer, self._state, self._bar, self._res = LogWriter(log), state, bar, res
        self._writer.start()
        loader = _Loader(job, todo, job.pipeline.prefetch)
        loader.start()
        pool = ThreadPoolExecutor(encoders, thread_name_prefix="benzin-encode")
        try:
            for item in loader.items():
                if stop.is_set():
                    break
                if item.cameras is not None and job.cameras.fixed_count() is None:
                    bar.add_total(len(item.cameras) * len(item.variants))
                error = item.error and f"load: {item.error}"
                if error is None:
                    try:
                        self._render_model(item, pool, stop)
                    except (DeviceLostError, OutputError):
                        raise  # the device is gone / the output cannot be written: nothing else would work
                    except Exception as exc:  # this model's data broke the render; the others may not
                        error = f"render: {_error_text(exc)}"
                if error:
                    stage, _, text = error.partition(": ")
                    self._pending.append(({"kind": "failed", "model": item.entry.key, "stage": stage,
                                           "error": text}, None))
                    res.failed[item.entry.key] = error
                    bar.status(item.entry.key, failed=len(res.failed))
                    if fail_fast:
                        res.stopped = True
                        break
                self._drain()
                gc.collect()  # worlds and models of finished models go now, not at some later collection
        finally:
            loader.close()
            try:
                self._drain(final=True)
            finally:
                pool.shutdown(wait=True)
                self._writer.close()  # every line written and fsync'd before we return
                bar.close()
        res.stopped = res.stopped or stop.is_set()
        res.signal = stop.signal
        res.seconds = time.perf_counter() - t0
        return res

    def _render_model(self, item, pool, stop: Stop) -> None:
        job, state, res = self.job, self._state, self._res
        entry, cams, variants = item.entry, item.cameras, item.variants
        views = len(cams)
        res.frames_total += views * len(variants)
        layout.write_model_documents(job, entry, cams, variants, item.model)
        clean_temp_files(layout.model_dir(job, entry.key) / "frames")
        clean_temp_files(layout.model_dir(job, entry.key))
        finished = True
        for li, variant in enumerate(variants):
            todo = [v for v in range(views) if layout.frame_key(entry.key, li * views + v) not in state.frames]
            res.frames_skipped += views - len(todo)
            self._bar.advance(views - len(todo))
            if not todo:
                continue
            if stop.is_set():
                finished = False
                break
            world, settings, rot = compose(item.model, variant, job.render, job.pose, entry.label,
                                           semantic_ids(job.models).get(entry.label))
            renderer = self._renderer(settings)
            self._bar.status(entry.key)
            arrays_iter = render_views(renderer, world, [placed(cams[v][0], rot) for v in todo], self.names,
                                       self.color_bits)
            for v, arrays in zip(todo, arrays_iter):
                index = li * views + v
                record = {"kind": "frame", "frame": layout.frame_key(entry.key, index), "model": entry.key,
                          "index": index, "view": v, "lighting": li}
                self._pending.append((record, pool.submit(_write_frame, job, entry.key, index, arrays)))
                self._drain()
                if stop.is_set():
                    break
            self._keep = world
            if stop.is_set() and v != todo[-1]:
                finished = False
                break
        if finished:
            self._pending.append(({"kind": "model", "model": entry.key, "frames": views * len(variants)}, None))
            res.models_done += 1

    def _drain(self, final: bool = False) -> None:
        """Log finished work in submission order; wait for the oldest when too much is in flight."""
        pending, batch = self._pending, []
        try:
            while pending and (final or len(pending) > self._limit or pending[0][1] is None or pending[0][1].done()):
                record, future = pending.popleft()
                if future is not None:
                    record = {**record, "files": future.result()}
                batch.append(record)
        finally:
            self._writer.put(batch)
            frames = [r for r in batch if r["kind"] == "frame"]
            for r in batch:
                if r["kind"] == "frame":
                    self._state.frames[r["frame"]] = r  # just written: no need to stat the files
                else:
                    self._state.add(r, self.job.output)
            self._res.frames_rendered += len(frames)
            self._bar.advance(len(frames))

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None
