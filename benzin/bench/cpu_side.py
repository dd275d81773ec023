"""The CPU-side benchmarks of issue #17 (``benzin bench --scene cpu,transforms,readback,firstframe``).

- ``cpu``: a static frame's CPU cost (scene A with 6 and 192 lights, and 10 .. 10,000 cube entities):
  ``idle_cpu_ms`` = ``render()``'s wall time right after a GPU sync (what the CPU alone costs, also on
  lavapipe, where a submit waits for the frame before it), ``idle_thread_cpu_ms`` = the calling
  thread's CPU time of that call (on lavapipe the "GPU" is other threads of this process),
  ``pipelined_cpu_ms`` = back to back, the Python and wgpu calls of one frame (bench/callcount.py).
- ``transforms``: moving N objects per frame: a ``TransformArray`` of 10,000 and 100,000 rows against
  10,000 entities with a Transform each; app update and render CPU apart.
- ``readback`` (readback_bench.py): frames/s including read-back to numpy at 512^2, 1080p, 4K.
- ``firstframe`` (first_frame.py): cold and warm first frames in fresh processes.

Every timing is a median (and p95) of repeated frames; ``say`` prints one line per configuration.
"""

from __future__ import annotations

import gc
import time

import numpy as np

from .callcount import count_static_frame
from .runner import make_renderer, new_device, say
from .sync import PixelSync
from .timing import stats

CPU_COUNTS = (10, 100, 1000, 10000)
A_LIGHTS = (6, 192)
BULK_COUNTS = (10_000, 100_000)
INDIVIDUAL_COUNT = 10_000  # entities with a Transform each, moved one by one (the path before TransformArray)


def time_frames(renderer, world, camera, budget_s=2.0, per_frame=None, lo=5, hi=200) -> dict:
    """idle (synced before each frame) and pipelined CPU ms of ``render``; ``per_frame(i)`` before each."""
    out = renderer.render(world, camera)
    sync = PixelSync(renderer.device.wgpu)
    for i in range(3):  # warm-up: plan, bundles, timer slots, descriptors
        if per_frame:
            per_frame(i)
        renderer.render(world, camera)
    sync(out.wgpu)
    idle, idle_thread, upd, piped = [], [], [], []
    gc.collect()
    gc.disable()
    try:
        start, i = time.perf_counter(), 3
        while len(idle) < hi and (len(idle) < lo or time.perf_counter() - start < budget_s / 2):
            sync(out.wgpu)
            if per_frame:
                u0 = time.perf_counter()
                per_frame(i)
                upd.append((time.perf_counter() - u0) * 1e3)
            t0, c0 = time.perf_counter(), time.thread_time()
            renderer.render(world, camera)
            idle.append((time.perf_counter() - t0) * 1e3)
            idle_thread.append((time.thread_time() - c0) * 1e3)
            i += 1
        sync(out.wgpu)
        start = time.perf_counter()
        while len(piped) < hi and (len(piped) < lo or time.perf_counter() - start < budget_s / 2):
            if per_frame:
                per_frame(i)
            t0 = time.perf_counter()
            renderer.render(world, camera)
            piped.append((time.perf_counter() - t0) * 1e3)
            i += 1
        sync(out.wgpu)
    finally:
        gc.enable()
    res = {"idle_cpu_ms": stats(idle), "idle_thread_cpu_ms": stats(idle_thread), "pipelined_cpu_ms": stats(piped)}
    if upd:
        res["update_ms"] = stats(upd)
    if per_frame is None:
        calls = count_static_frame(renderer, world, camera)
        res["calls"] = {"python": calls.python, "builtin": calls.builtin, "wgpu": calls.wgpu,
                        "wgpu_by_call": dict(calls.by_wgpu_call.most_common())}
    return res


def _config(opts, label, build, per_frame=None, settings=None):
    t0 = time.perf_counter()
    try:
        dev = new_device()
        spec = build()
        r = make_renderer(dev, opts.size, **(settings or {}))
        res = time_frames(r, spec.world, spec.camera, budget_s=min(opts.budget_s, 4.0),
                          per_frame=per_frame and (lambda i: per_frame(spec, i)))
        res.update(label=label, draws=int(r.scene.draw_count), seconds=round(time.perf_counter() - t0, 2))
        calls = res.get("calls", {})
        update = f", update {res['update_ms']['median']} ms" if "update_ms" in res else ""
        counts = f", {calls['python']} Python / {calls['wgpu']} wgpu calls" if calls else ""
        say(opts, f"  {label}: idle CPU {res['idle_cpu_ms']['median']} ms, "
                  f"pipelined {res['pipelined_cpu_ms']['median']} ms{update}{counts}")
        r.close()
        return res
    except Exception as exc:  # noqa: BLE001  (one broken configuration must not end the run)
        import traceback

        say(opts, f"  {label}: ERROR {type(exc).__name__}: {exc}")
        return {"label": label, "error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=6)}
    finally:
        gc.collect()


def run_cpu(opts, assets) -> list:
    from . import scenes as S

    out = []
    for lights in A_LIGHTS:
        out.append(_config(opts, f"scene A {lights} lights static", lambda n=lights: S.scene_a(n, assets)))
        out[-1].update(kind="A", lights=lights)
    for n in CPU_COUNTS:
        out.append(_config(opts, f"{n} entities static", lambda n=n: S.scene_instances(n)))
        out[-1].update(kind="instances", instances=n)
    return out


def _bulk_scene(n):
    """``n`` cubes as one TransformArray entity (the bulk path), 6 lights."""
    from ..scene import ModelInstance, Transform, TransformArray
    from . import scenes as S

    spec = S.scene_instances(0)
    side = int(np.ceil(np.sqrt(n)))
    t = np.zeros((n, 3))
    t[:, 0] = (np.arange(n) % side - side / 2) * 0.25
    t[:, 1] = 0.1
    t[:, 2] = (np.arange(n) // side - side / 2) * 0.25
    spec.world.create_entity(Transform(), TransformArray(translation=t), ModelInstance(_cube()))
    half = side * 0.25 / 2
    spec.camera.look_at((0.0, half * 1.6 + 1.0, half * 1.8 + 1.0), (0.0, 0.0, 0.0))
    spec.name, spec.triangles = f"TransformArray {n}", 12 * n
    return spec


def _cube():
    from ..scene import cube
    from ..scene.model import Material
    from .scenes import single_mesh_model

    mat = Material(name="cube", base_color_factor=(0.7, 0.5, 0.3, 1.0), metallic_factor=0.0, roughness_factor=0.5)
    return single_mesh_model(cube(0.15), "small cube", mat)


def move_array(spec, frame):
    """Every row gets a new height (in place, then mark_dirty): the bulk path's per-frame update."""
    from ..scene import TransformArray

    for _, arr in spec.world.get_component(TransformArray):
        arr.translation[:, 1] = 0.1 + 0.05 * np.sin(frame * 0.1)
        arr.mark_dirty()


def run_transforms(opts) -> list:
    from . import scenes as S

    out = []
    for n in BULK_COUNTS:
        out.append(_config(opts, f"TransformArray {n:,} moving", lambda n=n: _bulk_scene(n), per_frame=move_array,
                           settings={"lighting": "compute"}))
        out[-1].update(kind="bulk", moving=n)
    n = INDIVIDUAL_COUNT
    out.append(_config(opts, f"{n:,} Transforms moving", lambda: S.scene_instances(n, True),
                       per_frame=lambda spec, i: S.animate_transforms(spec.world, i), settings={"lighting": "compute"}))
    out[-1].update(kind="individual", moving=n)
    return out
