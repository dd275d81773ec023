"""One process-wide thread pool for CPU work that releases the GIL: image decoding, mip chains, pipeline
compiles (a leaf module every layer may use).

``thread_map(fn, items)`` is ``[fn(x) for x in items]`` run on the pool, results in order; the first
exception (in item order) is raised, as the serial loop would. PIL's decoders, numpy's large array
operations and wgpu-native's shader and pipeline compiles all run without the GIL, so on a 16-core
host five 2048^2 textures decode in about the time of one. ``BENZIN_THREADS`` sets the pool size
(1 = everything serial); a call made from inside a pool task runs serially (no nested waits, so no
deadlock).
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

_pool = None
_lock = threading.Lock()
_inside = threading.local()


def thread_count() -> int:
    env = os.environ.get("BENZIN_THREADS", "").strip()
    if env.isdigit() and int(env) >= 1:
        return int(env)
    return max(1, min(os.cpu_count() or 1, 16))


def _executor():
    global _pool
    if _pool is None:
        with _lock:
            if _pool is None:
                _pool = ThreadPoolExecutor(max_workers=thread_count(), thread_name_prefix="benzin")
    return _pool


def _run(fn, x):
    _inside.active = True
    try:
        return fn(x)
    finally:
        _inside.active = False


def thread_map(fn, items) -> list:
    """``[fn(x) for x in items]`` on the pool (serial for one item, one thread, or inside a pool task)."""
    items = list(items)
    if len(items) < 2 or thread_count() < 2 or getattr(_inside, "active", False):
        return [fn(x) for x in items]
    futures = [_executor().submit(_run, fn, x) for x in items]
    try:
        return [f.result() for f in futures]
    finally:
        for f in futures:
            f.cancel()  # after a failure, what has not started yet does not run
