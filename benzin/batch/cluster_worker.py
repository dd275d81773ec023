"""The Ray actor that renders shards: one GPU (or one lavapipe device) per actor, one model per shard.

An actor keeps its device and renderer across shards (pipelines are compiled once). A shard
writes its frames straight to the shared output folder and its records to its own log
``_shards/MODEL.jsonl``; only a small summary goes back through Ray, never an image. A retried
shard (its first worker died) reads that log and the main one and renders only what is missing.
"""

from __future__ import annotations

import os
import threading

from . import layout
from .interrupt import Stop
from .manifest import Manifest, load_state


def _pick_adapter() -> None:
    """Point benzin at the GPU Ray gave this actor: the N-th adapter of the best kind.

    Ray sets CUDA_VISIBLE_DEVICES, which Vulkan ignores, so the actor names its GPU by index
    (``BENZIN_ADAPTER=#N``); on identical GPUs Vulkan and CUDA both list them in PCI order.
    """
    import ray

    ids = ray.get_gpu_ids()
    if ids and "BENZIN_ADAPTER" not in os.environ:
        os.environ["BENZIN_ADAPTER"] = f"#{int(ids[0])}"


class ShardWorker:
    def __init__(self, job):
        _pick_adapter()
        from .runner import Session

        self.job = job
        self.session = Session(job)
        self.stop_flag = Stop()
        self._lock = threading.Lock()  # one shard at a time; stop() may come in on a second thread

    def run_shard(self, key: str, done: list) -> dict:
        """Render the model ``key`` except the frame indices ``done`` (the driver's merged log says so)."""
        with self._lock:
            job = self.job
            entry = job.model(key)
            log_path = layout.shard_log(job, key)
            state = load_state(job.output, logs=[log_path])  # left by an attempt whose driver died
            state.frames.update({layout.frame_key(key, i): {} for i in done})
            with Manifest(log_path, job.fsync) as log:
                res = self.session.render_models([entry], log, state, self.stop_flag)
            return {"model": key, "pid": os.getpid(), **res.to_dict()}

    def stop(self) -> None:
        self.stop_flag.set()

    def pid(self) -> int:
        return os.getpid()
