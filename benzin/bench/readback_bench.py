"""Frames/s including read-back to numpy (``benzin bench --scene readback``), next to the GPU-only bound.

Scene A (6 lights), a 64-view orbit, at 512^2, 1920x1080 and 3840x2160 (or the ``--size`` given when
it is not the default): per size, ``render_only_fps`` (frames back to back, one sync at the end: what
the GPU and the CPU together sustain without read-back), ``gpu_bound_fps`` (1000 / the median GPU
timestamp total of a frame) and, per output set, ``Renderer.render_many`` frames/s with the arrays
in Python's hands. Output sets: color; color + depth (the G-buffer depth, ``keep_gbuffer``); all =
color, depth, HDR and every G-buffer target. Target (issue #17): color + depth at 512^2 >= 80 % of
the GPU-only rate on the H100.
"""

from __future__ import annotations

import copy
import gc
import time

import numpy as np

from .runner import new_device, say
from .sync import PixelSync

SIZES = ((512, 512), (1920, 1080), (3840, 2160))
DEFAULT_SIZE = (1920, 1080)


def _orbit(camera, n):
    eye = camera.position
    target = eye + camera.forward * 4.5
    r = np.linalg.norm((eye - target)[[0, 2]])
    cams = []
    for i in range(n):
        c = copy.deepcopy(camera)
        a = np.arctan2(eye[0] - target[0], eye[2] - target[2]) + 0.6 * np.sin(2 * np.pi * i / n)
        c.look_at((target[0] + r * np.sin(a), eye[1], target[2] + r * np.cos(a)), target)
        cams.append(c)
    return cams


def _count(per_frame_s, budget_s, lo=8, hi=240):
    return int(max(lo, min(hi, budget_s / max(per_frame_s, 1e-6))))


def measure_size(dev, spec, size, budget_s=1.0) -> dict:
    from ..render.renderer import Renderer
    from ..render.settings import RenderSettings
    from .timing import RecordingTimers

    r = Renderer(dev, size, RenderSettings(), timers=True, keep_gbuffer=True)
    r.timers = RecordingTimers(dev)
    world, cams = spec.world, _orbit(spec.camera, 64)
    sync = PixelSync(dev.wgpu)
    out = r.render(world, cams[0])
    list(r.render_many(world, cams[:4], ("color",)))  # warm: readback ring, plan, pipelines
    sync(out.wgpu)
    t0 = time.perf_counter()
    for c in cams[:4]:
        r.render(world, c)
    sync(out.wgpu)
    n = _count((time.perf_counter() - t0) / 4, budget_s)
    r.timers.collect(wait=True)
    r.timers.frames.clear()
    gc.collect()
    t0 = time.perf_counter()
    for i in range(n):
        r.render(world, cams[i % len(cams)])
    sync(out.wgpu)
    render_fps = n / (time.perf_counter() - t0)
    r.timers.collect(wait=True)
    gpu = [sum(f.values()) for f in r.timers.frames]
    gpu_ms = float(np.median(gpu)) if gpu else None
    texture_names = [name for name, info in r.plan.resources.items() if info.kind == "texture"]
    sets = {"color": ("color",), "color+depth": ("color", "depth"),
            "all": ("color", "depth", "hdr") + tuple(nm for nm in texture_names if nm.startswith("gb."))}
    res = {"size": list(size), "frames": n, "render_only_fps": round(render_fps, 2),
           "gpu_ms": None if gpu_ms is None else round(gpu_ms, 4),
           "gpu_bound_fps": None if not gpu_ms else round(1000.0 / gpu_ms, 2), "outputs": {}}
    for label, names in sets.items():
        list(r.render_many(world, cams[:3], names))  # the ring sized for this set
        t0 = time.perf_counter()
        nbytes = 0
        for i, frame in enumerate(r.render_many(world, (cams[i % len(cams)] for i in range(n)), names)):
            nbytes += sum(a.nbytes for a in frame.values())
        dt = time.perf_counter() - t0
        fps = n / dt
        bound = res["gpu_bound_fps"]
        res["outputs"][label] = {"names": list(names), "fps": round(fps, 2), "bytes_per_frame": nbytes // n,
                                 "mb_per_frame": round(nbytes / n / 2**20, 2),
                                 "of_render_only": round(fps / render_fps, 3),
                                 "of_gpu_bound": None if not bound else round(fps / bound, 3),
                                 "ring_waits": r.readback.waits}
    r.close()
    return res


def run_readback(opts, assets) -> list:
    from . import scenes as S

    sizes = SIZES if tuple(opts.size) == DEFAULT_SIZE else (tuple(opts.size),)
    out = []
    dev = new_device()
    spec = S.scene_a(6, assets)
    for size in sizes:
        label = f"readback {size[0]}x{size[1]}"
        try:
            res = measure_size(dev, spec, size, budget_s=min(opts.budget_s, 1.5))
            res["label"] = label
            o = res["outputs"]
            say(opts, f"  {label}: GPU-only {res['gpu_bound_fps']} fps, render-only {res['render_only_fps']} fps; "
                      + ", ".join(f"{k} {v['fps']} fps ({v['of_gpu_bound']} of GPU-only)" for k, v in o.items()))
        except Exception as exc:  # noqa: BLE001
            import traceback

            say(opts, f"  {label}: ERROR {type(exc).__name__}: {exc}")
            res = {"label": label, "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=6)}
        out.append(res)
        gc.collect()
    return out
