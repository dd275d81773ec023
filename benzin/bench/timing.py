"""Measuring one configuration: first frame, GPU time per pass, CPU encode time, synced wall time, memory.

Phases, in order, on one renderer:

1. **first frame**: renderer creation + the first ``render`` (graph compile, pipeline creation,
   uploads, environment build) + a GPU sync. With the scene's CPU load time this is the first-frame time.
2. **warm-up**: ``warmup`` frames, not recorded.
3. **pipelined**: frames back to back, never waiting for the GPU. ``perf_counter`` around
   ``renderer.render`` is the CPU time to build and submit a frame; the renderer's timestamp
   queries give GPU ms per pass (read back without stalling; a frame whose query slot is still in
   flight goes untimed, so we run until ``frames`` frames are timed or the time budget is spent).
4. **synced**: ``render`` + a 1-pixel read-back of the output per frame (wall time): the
   apples-to-apples number against the peer, measured exactly as the peer is.
"""

from __future__ import annotations

import gc
import time

import numpy as np

from ..gpu.timers import GpuTimers
from .sync import PixelSync


class RecordingTimers(GpuTimers):
    """GpuTimers that also keep every measured frame (pass -> ms), for medians/p95 of the total."""

    def __init__(self, device, **kw):
        super().__init__(device, ring=kw.pop("ring", 8), history=kw.pop("history", 100_000), **kw)
        self.frames: list[dict] = []

    def _record(self, frame):
        if frame:
            self.frames.append(dict(frame))
        super()._record(frame)


def stats(values) -> dict:
    v = np.asarray([x for x in values if x is not None], np.float64)
    if v.size == 0:
        return {"n": 0, "median": None, "p5": None, "p95": None, "mean": None, "min": None}
    return {"n": int(v.size), "median": round(float(np.median(v)), 4), "p5": round(float(np.percentile(v, 5)), 4),
            "p95": round(float(np.percentile(v, 95)), 4),
            "mean": round(float(v.mean()), 4), "min": round(float(v.min()), 4)}


def graph_memory(renderer) -> dict:
    plan = renderer.plan
    if plan is None:
        return {}
    res = plan.resources.values()
    imported = sum(r.bytes for r in res if r.imported)
    transient = plan.transient_bytes
    out = {"transient_bytes": int(transient), "unaliased_transient_bytes": int(plan.unaliased_bytes),
           "imported_bytes": int(imported), "peak_bytes": int(transient + imported),
           "resources": {r.name: {"bytes": int(r.bytes), "imported": bool(r.imported), "format": r.format,
                                  "slot": r.slot} for r in res}}
    scene_bytes = getattr(renderer.scene, "gpu_bytes", None)
    if scene_bytes is not None:
        out["scene_bytes"] = int(scene_bytes() if callable(scene_bytes) else scene_bytes)
    return out


def measure(renderer, spec, frames: int = 200, warmup: int = 20, sync_frames: int | None = None,
            budget_s: float = 25.0, per_frame=None, want_hdr: bool = False, min_frames: int = 3,
            outputs=None) -> dict:
    """Run the phases above; ``per_frame(frame_index)`` (optional) mutates the world before each frame
    (its time is reported apart as ``update_ms``); the time budget never stops it before ``min_frames``
    frames are timed."""
    world, camera = spec.world, spec.camera
    dev = renderer.device
    if renderer.timers is not None and not isinstance(renderer.timers, RecordingTimers):
        renderer.timers = RecordingTimers(dev)
    timers = renderer.timers
    t0 = time.perf_counter()
    out = renderer.render(world, camera, want_hdr=want_hdr, outputs=outputs)
    sync = PixelSync(dev.wgpu)
    sync(out.wgpu)
    first_render_s = time.perf_counter() - t0
    result = {"first_render_s": round(first_render_s, 4), "load_s": round(spec.load_s, 4),
              "first_frame_s": round(first_render_s + spec.load_s + getattr(renderer, "_bench_create_s", 0.0), 4),
              "timer_mode": timers.mode if timers else "off", "triangles": int(renderer.scene.triangles),
              "draws": int(renderer.scene.draw_count), "lights": int(renderer.lights.count),
              "lighting": renderer.lighting_mode, "internal_size": list(renderer.internal_size)}
    frame_no = 1
    for _ in range(warmup):
        if per_frame:
            per_frame(frame_no)
        renderer.render(world, camera, want_hdr=want_hdr, outputs=outputs)
        frame_no += 1
    sync(out.wgpu)
    if timers is not None:
        timers.collect(wait=True)
        timers.frames.clear()
        timers.frames_skipped = 0
    gc.collect()
    gc.disable()  # a collection inside a timed frame is noise, not renderer cost
    try:
        cpu, upd = [], []
        start = time.perf_counter()
        issued = 0
        while True:
            if per_frame:
                u0 = time.perf_counter()
                per_frame(frame_no)
                upd.append((time.perf_counter() - u0) * 1e3)
            c0 = time.perf_counter()
            renderer.render(world, camera, want_hdr=want_hdr, outputs=outputs)
            cpu.append((time.perf_counter() - c0) * 1e3)
            frame_no += 1
            issued += 1
            timed = len(timers.frames) if timers is not None else issued
            over_budget = time.perf_counter() - start > budget_s and timed >= min_frames
            if timed >= frames or issued >= 4 * frames or over_budget:
                break
        pipelined_s = time.perf_counter() - start
        sync(out.wgpu)
        if timers is not None:
            timers.collect(wait=True)
        gpu_frames = list(timers.frames) if timers is not None else []  # the pipelined frames only
        wall = []
        n_sync = sync_frames if sync_frames is not None else max(3, min(frames, 100))
        s_start = time.perf_counter()
        for _ in range(n_sync):
            if per_frame:
                per_frame(frame_no)
            w0 = time.perf_counter()
            o = renderer.render(world, camera, want_hdr=want_hdr, outputs=outputs)
            sync(o.wgpu)
            wall.append((time.perf_counter() - w0) * 1e3)
            frame_no += 1
            if time.perf_counter() - s_start > budget_s / 2 and len(wall) >= 3:
                break
    finally:
        gc.enable()
    if timers is not None:
        timers.collect(wait=True)
    passes = sorted({k for f in gpu_frames for k in f})
    result.update({
        "frames_issued": issued, "frames_timed": len(gpu_frames),
        "frames_untimed": int(timers.frames_skipped) if timers is not None else 0,
        "pipelined_fps": round(issued / pipelined_s, 2) if pipelined_s > 0 else None,
        "gpu_total_ms": stats(sum(f.values()) for f in gpu_frames),
        "gpu_pass_ms": {p: stats(f[p] for f in gpu_frames if p in f) for p in passes},
        "cpu_encode_ms": stats(cpu),
        "wall_synced_ms": stats(wall),
        "memory": graph_memory(renderer),
    })
    if upd:
        result["update_ms"] = stats(upd)
    return result


def p(d, *keys, default=None):
    """Nested get: p(result, 'gpu_total_ms', 'median')."""
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return default
        d = d[k]
    return d

