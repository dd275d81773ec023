"""``benzin batch JOB --ray [ADDRESS]``: the job sharded by model over Ray actors, one GPU each.

The driver (this process) owns the main manifest. Each actor (``cluster_worker.ShardWorker``)
renders one model at a time into the shared output folder and its own shard log; when a shard
returns, or its worker dies, the driver merges that log (frames it already has are dropped, so
each frame is logged once). A shard whose worker died is queued again, on a new actor, up to
``cluster.max_retries`` times; after that the model is logged as failed. Images never pass
through Ray's object store: actors return a few counters. If the driver dies, ``--resume`` folds
the shard logs left behind into the manifest and goes on.

Placement: ``num_gpus`` per actor when the cluster has GPUs, else ``num_cpus`` per actor (one
lavapipe device each). The output folder must be a path every node sees (NFS, Lustre, a mount).
"""

from __future__ import annotations

import logging
import time
from collections import deque

from ..errors import BenzinError, ConfigError
from . import layout
from .frames import check_outputs
from .interrupt import Stop, signals_stop
from .manifest import Manifest, State, fold_shards, load_state, merge
from .progress import Progress
from .runner import Result


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ConfigError("--ray needs Ray: pip install 'benzin[cluster]'") from None
    return ray


def placement(job, resources: dict) -> tuple:
    """(actor options, worker count) for the cluster's resources."""
    c = job.cluster
    gpus, cpus = float(resources.get("GPU", 0)), float(resources.get("CPU", 1))
    if gpus >= c.num_gpus:
        return {"num_gpus": c.num_gpus, "num_cpus": min(c.num_cpus, cpus)}, c.workers or max(1, int(gpus // c.num_gpus))
    return {"num_cpus": c.num_cpus}, c.workers or max(1, int(cpus // c.num_cpus))


class _Tails:
    """Frames finished so far per running shard, from the shard logs' growth (for the progress bar)."""

    def __init__(self, job):
        self.job, self.seen = job, {}

    def poll(self, keys) -> int:
        new = 0
        for key in keys:
            path = layout.shard_log(self.job, key)
            off, n = self.seen.get(key, (0, 0))
            try:
                with open(path, "rb") as f:
                    f.seek(off)
                    chunk = f.read()
            except OSError:
                continue
            chunk = chunk[: chunk.rfind(b"\n") + 1]
            k = chunk.count(b'"kind": "frame"')
            self.seen[key] = (off + len(chunk), n + k)
            new += k
        return new

    def forget(self, key) -> int:
        return self.seen.pop(key, (0, 0))[1]


class _Driver:
    def __init__(self, ray, job, log, state, stop, fail_fast, progress):
        self.ray, self.job, self.log, self.state, self.stop = ray, job, log, state, stop
        self.fail_fast = fail_fast
        self.have = set(state.frames)
        self.done = {}
        for k in state.frames:
            model, _, index = k.partition("/")
            self.done.setdefault(model, []).append(int(index))
        self.res = Result()
        self.progress = progress
        self.tails = _Tails(job)

    def _merge(self, key) -> int:
        new = merge(self.log, layout.shard_log(self.job, key), self.have)
        frames = [r for r in new if r.get("kind") == "frame"]
        for r in new:
            if r.get("kind") != "frame":
                self.state.add(r, self.job.output)
        for r in frames:
            self.done.setdefault(key, []).append(r["index"])
        self.res.frames_rendered += len(frames)
        self.bar.advance(len(frames) - self.tails.forget(key))
        return len(frames)

    def run(self) -> Result:
        ray, job, res = self.ray, self.job, self.res
        from .cluster_worker import ShardWorker
        from .plan import lighting_count

        t0 = time.perf_counter()
        todo = []
        for m in job.models:
            if self.state.model_complete(m.key):
                n = self.state.models[m.key]["frames"]
                res.frames_total += n
                res.frames_skipped += n
                res.models_done += 1
            else:
                todo.append(m.key)
        fixed = job.cameras.fixed_count()
        total = res.frames_total + (fixed * lighting_count(job) * len(todo) if fixed is not None else 0)
        already = res.frames_skipped + sum(len(self.done.get(k, ())) for k in todo)
        self.bar = Progress(total, already, self.progress, f"{job.name} (ray)")
        options, workers = placement(job, ray.cluster_resources())
        Worker = ray.remote(max_restarts=0, max_task_retries=0, max_concurrency=2, **options)(ShardWorker)
        queue = deque((k, 0) for k in todo)
        idle, running, stop_sent = [], {}, False
        try:
            while running or (queue and not self.stop.is_set()):
                while queue and not self.stop.is_set() and (idle or len(running) < workers):
                    actor = idle.pop() if idle else Worker.remote(job)  # new ones also replace dead ones
                    key, attempt = queue.popleft()
                    ref = actor.run_shard.remote(key, sorted(self.done.get(key, ())))
                    running[ref] = (actor, key, attempt)
                if self.stop.is_set() and not stop_sent:
                    for actor, _, _ in running.values():
                        actor.stop.remote()
                    stop_sent = True
                ready, _ = ray.wait(list(running), num_returns=1, timeout=0.5)
                self.bar.advance(self.tails.poll([k for _, k, _ in running.values()]))
                for ref in ready:
                    actor, key, attempt = running.pop(ref)
                    if self._finish(ref, actor, key, attempt, queue):
                        idle.append(actor)
        finally:
            for actor, _, _ in running.values():
                ray.kill(actor)
            for actor in idle:
                ray.kill(actor)
            self.bar.close()
        res.stopped = res.stopped or self.stop.is_set()
        res.signal = self.stop.signal
        res.seconds = time.perf_counter() - t0
        return res

    def _finish(self, ref, actor, key, attempt, queue) -> bool:
        """Handle one returned shard; whether its actor can take another."""
        ray, res = self.ray, self.res
        try:
            out = ray.get(ref)
        except ray.exceptions.RayTaskError as exc:  # the shard raised: the actor lives
            cause = getattr(exc, "cause", None)
            self._merge(key)
            if isinstance(cause, BenzinError) and not isinstance(cause, ConfigError):
                return self._retry(actor, key, attempt, queue, f"{type(cause).__name__}: {cause}")
            self.stop.set()
            raise cause if isinstance(cause, BaseException) else exc
        except ray.exceptions.RayError as exc:  # the worker process died (killed, OOM, node lost)
            self._merge(key)
            return self._retry(actor, key, attempt, queue, f"{type(exc).__name__}: {str(exc).splitlines()[0]}")
        if self.job.cameras.fixed_count() is None:  # the files' own cameras: known once a shard ran
            self.bar.add_total(out["frames_total"] - out["frames_skipped"])
        self._merge(key)
        res.frames_total += out["frames_total"]
        res.frames_skipped += out["frames_skipped"]
        res.models_done += out["models_done"]
        res.failed.update(out["failed"])
        self.bar.status(key, failed=len(res.failed))
        if out["failed"] and self.fail_fast:
            res.stopped = True
            self.stop.set()
        return True

    def _retry(self, actor, key, attempt, queue, error) -> bool:
        self.ray.kill(actor)
        if attempt < self.job.cluster.max_retries and not self.stop.is_set():
            self.res.retries += 1
            queue.append((key, attempt + 1))
        else:
            text = f"worker: failed {attempt + 1} times, last: {error}"
            self.log.append([{"kind": "failed", "model": key, "stage": "worker", "error": text}])
            self.res.failed[key] = text
            if self.fail_fast:
                self.res.stopped = True
                self.stop.set()
        return False


def run_ray(job, address=None, resume=False, fail_fast=False, progress=True, verify=False,
            stop: Stop | None = None) -> Result:
    ray = _import_ray()
    stop = stop or Stop()
    check_outputs(o.name for o in job.outputs)
    layout.prepare(job, resume)
    if resume:
        fold_shards(job.output, job.fsync)
    state = load_state(job.output, verify, [layout.manifest_path(job)]) if resume else State()
    started = not ray.is_initialized()
    if started:
        ray.init(address=address, include_dashboard=False, log_to_driver=False, logging_level=logging.WARNING)
    try:
        with Manifest(layout.manifest_path(job), job.fsync) as log, signals_stop(stop, quiet=not progress):
            return _Driver(ray, job, log, state, stop, fail_fast, progress).run()
    finally:
        if started:
            ray.shutdown()
