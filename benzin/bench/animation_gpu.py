"""Skinned characters animated and drawn: the GPU deformation pass and the CPU per frame (``--scene animation``).

Per configuration: N instances of ``procedural_rig.skinned_tube`` (~5k vertices skinned to a 30-joint
chain, one LINEAR clip), each playing at its own speed, so every frame every pose moves and every
vertex is deformed again; a fresh device and renderer at ``SIZE`` (the deformation's cost does not
depend on the resolution: small, so that lavapipe keeps up), no environment, the default sun. Per
frame, timed with ``perf_counter`` / ``process_time``:

- ``animate_ms``: ``animation.update(world, dt)`` (clocks, channels, hierarchy, joint palettes);
- ``sync_ms``: ``SceneGPU.sync`` inside ``render`` (version checks, the posed draw matrices, the one
  palette/weight upload and the list of jobs to redo);
- ``cpu_ms`` = animate + sync: the CPU cost of animating the characters (the issue's <= 2 ms);
- ``render_cpu_ms``: the whole ``render`` call (sync, uniforms, encode, submit; on lavapipe a submit
  may wait for the GPU);
- GPU: timestamps per pass (``RecordingTimers``): ``deform_gpu_ms`` (the issue's <= 1 ms) and the
  frame's total.

Medians and p95 over the timed frames after a warm-up, the garbage collector off while timing.
"""

from __future__ import annotations

import gc
import time

import numpy as np

from .animation import animated_tubes, run_configs
from .timing import RecordingTimers, stats

SIZE = (320, 180)
# (label, instances, vertices, joints, morph targets)
CONFIGS = (
    ("100 x 5k vertices, 30 joints", 100, 5000, 30, 0),
    ("100 x 5k vertices, 30 joints, 8 morph targets", 100, 5000, 30, 8),
)
TARGETS = {"deform_gpu_ms": 1.0, "cpu_ms": 2.0}  # the budget for 100 characters on the H100


def _scene(instances, vertices, joints, morphs):
    from ..scene import PerspectiveCamera

    side = int(np.ceil(np.sqrt(instances)))
    world, model = animated_tubes(instances, vertices, joints, morphs,
                                  lambda i: np.array([i % side, 0.0, -(i // side)], np.float64))
    cam = PerspectiveCamera(yfov=np.radians(50.0), aspect=SIZE[0] / SIZE[1], znear=0.1)
    cam.look_at((side / 2, side * 0.6, side * 0.9), (side / 2, 0.5, -side / 2))
    return world, cam, model


def measure_gpu_config(label, instances, vertices, joints, morphs, frames=200, warmup=20, budget_s=10.0,
                       device=None) -> dict:
    from ..gpu.device import Device
    from ..render.renderer import Renderer
    from ..render.settings import RenderSettings
    from ..scene import animation

    dev = device or Device.create()
    world, cam, model = _scene(instances, vertices, joints, morphs)
    r = Renderer(dev, SIZE, RenderSettings(), timers=False)
    r.timers = RecordingTimers(dev)
    sync_times = []
    sync = r.scene.sync

    def timed_sync(w):
        t0 = time.perf_counter()
        out = sync(w)
        sync_times.append((time.perf_counter() - t0) * 1e3)
        return out

    r.scene.sync = timed_sync
    system = animation.update(world, 0.0)
    dt = 1.0 / 60.0
    for _ in range(max(warmup, 1)):
        system.update(world, dt)
        r.render(world, cam)
    r.frames.wait_all()
    r.timers.collect(wait=True)
    r.timers.frames.clear()
    sync_times.clear()
    anim, cpu, render_cpu = [], [], []
    gc.disable()
    try:
        t_end = time.perf_counter() + budget_s
        while len(anim) < frames and time.perf_counter() < t_end:
            c0, w0 = time.process_time(), time.perf_counter()
            system.update(world, dt)
            w1 = time.perf_counter()
            r.render(world, cam)
            w2 = time.perf_counter()
            anim.append((w1 - w0) * 1e3)
            render_cpu.append((w2 - w1) * 1e3)
            cpu.append((time.process_time() - c0) * 1e3)
    finally:
        gc.enable()
    r.frames.wait_all()
    r.timers.collect(wait=True)
    gpu = r.timers.frames
    deform = [f.get("deform") for f in gpu]
    prim = model.meshes[0].primitives[0]
    res = {"label": label, "instances": instances, "vertices": prim.vertex_count, "joints": joints,
           "morph_targets": morphs, "size": list(SIZE), "frames_timed": len(anim), "gpu_frames_timed": len(gpu),
           "deformed_vertices_per_frame": r.scene.deformer.threads, "animate_ms": stats(anim),
           "sync_ms": stats(sync_times), "cpu_ms": stats([a + s for a, s in zip(anim, sync_times)]),
           "render_cpu_ms": stats(render_cpu), "process_cpu_ms": stats(cpu), "deform_gpu_ms": stats(deform),
           "gpu_total_ms": stats([sum(f.values()) for f in gpu]), "device": dev.name, "backend": dev.backend,
           "passes": sorted({k for f in gpu for k in f})}
    res["targets"] = {k: {"limit_ms": v, "median_ms": res[k]["median"],
                          "met": res[k]["median"] is not None and res[k]["median"] <= v} for k, v in TARGETS.items()}
    r.close()
    return res


def run_animation_gpu(opts) -> list:
    return run_configs(CONFIGS, measure_gpu_config, opts,
                       lambda res: f"deform GPU {res['deform_gpu_ms']['median']} ms (p95 "
                                   f"{res['deform_gpu_ms']['p95']}), CPU animate+sync {res['cpu_ms']['median']}"
                                   f" ms, render() {res['render_cpu_ms']['median']} ms", prefix="GPU ")
