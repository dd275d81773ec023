"""One orbit job in a fresh process: ``python -m benzin.bench.orbit_job '<json config>'``.

The job (issue 21): DamagedHelmet (bundled), one sun + constant ambient, no environment, a camera
orbiting it; every frame is rendered and read back whole into numpy. ``engine`` is ``benzin`` or
``pygfx`` (0.17, 1 spp, ``ppaa="none"``, ``pixel_scale=1``). The clock starts before the renderer's
import, so ``first_frame_s`` is what a user waits for: import, device, model load, first frame in numpy.
``cpu_ms_per_frame`` (CPU time of every thread per frame) is the load-robust figure on a CPU adapter, and
``first_frame_cpu_s`` (the process's CPU seconds up to the first frame in numpy) the load-robust first frame.
The sun casts no shadow in either engine (pygfx's lights cast none by default; benzin's sun would).
``job`` ``"default"`` orbits the default scene instead (``orbit_scenes.py``: DamagedHelmet, the sphere grid, the
floor, ``lights`` of the thesis's grid with their markers, the sky as background and image light).
Prints one line ``BENCH_JSON {...}``. benzin's ``api`` is ``render`` (``render(world, camera).read()`` a frame,
as the pygfx loop does) or ``render_many`` (``Renderer.render_many``: the same views and read-backs with up to
``in_flight`` frames submitted ahead, so the CPU records the next view while the adapter draws). Frames/s and CPU
are measured without GPU timers (a user's loop has none: ``Renderer(timers=False)`` is the default); with
``timers`` (default on) the views are drawn once more with timestamps for the GPU ms per pass.
"""

from __future__ import annotations

import json
import math
import os
import resource
import sys
import time

T0 = time.perf_counter()


def cpu_s() -> float:
    """CPU seconds of this process, every thread (a CPU adapter's raster threads too): on a shared machine
    this barely moves with the load, unlike wall time."""
    u = resource.getrusage(resource.RUSAGE_SELF)
    return u.ru_utime + u.ru_stime


def orbit_eye(i: int, frames: int, radius: float = 3.2, height: float = 0.6) -> tuple:
    a = 2.0 * math.pi * i / max(frames, 1)
    return (radius * math.sin(a), height, radius * math.cos(a))


def run_benzin(cfg) -> dict:
    import numpy as np

    from benzin.gpu.device import Device
    from benzin.gpu.timers import GpuTimers
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings
    from benzin.scene import PerspectiveCamera

    from .orbit_scenes import AMBIENT, benzin_world, orbit_view

    w, h = cfg["size"]
    dev = Device.create()
    world = benzin_world(cfg)
    yfov, radius, height, target = orbit_view(cfg)
    settings = dict(cfg.get("settings") or {})
    api, in_flight = cfg.get("api", "render"), int(cfg.get("in_flight", 2))
    if api not in ("render", "render_many"):
        raise ValueError(f"api must be 'render' or 'render_many', got {api!r}")
    r = Renderer(dev, (w, h), RenderSettings(ambient=AMBIENT, **settings))
    cam = PerspectiveCamera(yfov=math.radians(yfov), aspect=w / h, znear=0.05)
    frames = int(cfg["frames"])

    def frame(i):
        cam.look_at(orbit_eye(i, frames, radius, height), target)
        img = r.render(world, cam).read()
        return np.asarray(img)

    def views(first_view, n):  # render_many: a camera per view, made as the frames are submitted
        for i in range(first_view, first_view + n):
            c = PerspectiveCamera(yfov=math.radians(yfov), aspect=w / h, znear=0.05)
            c.look_at(orbit_eye(i, frames, radius, height), target)
            yield c

    def run(first_view, n):
        img = None
        if api == "render_many":
            for out in r.render_many(world, views(first_view, n), in_flight=in_flight):
                img = out["color"]
        else:
            for i in range(first_view, first_view + n):
                img = frame(i)
        return img

    img = frame(0)
    first, first_cpu = time.perf_counter() - T0, cpu_s()
    run(1, int(cfg.get("warmup", 2)))
    t, c = time.perf_counter(), cpu_s()
    img = run(0, frames)
    wall, cpu = time.perf_counter() - t, cpu_s() - c
    passes = {}
    if cfg.get("timers", True):  # the pass breakdown, from the same views drawn again with timestamps
        r.timers = GpuTimers(dev)
        run(0, min(frames, 16))  # (bounded: a slow row must not double its time against the job's timeout)
        r.timers.collect(wait=True)
        passes = {k: round(float(v), 3) for k, v in r.timers.medians().items()}
    out = {"engine": "benzin", "api": api, "first_frame_s": round(first, 3), "first_frame_cpu_s": round(first_cpu, 3),
           "fps": round(frames / wall, 3),
           "frame_ms": round(wall / frames * 1e3, 2),
           "cpu_ms_per_frame": round(cpu / frames * 1e3, 2), "gpu_pass_ms": passes, "adapter": dev.name,
           "backend": dev.backend, "lighting": r.lighting_mode,
           "geometry": r.features.geometry if r.features else r.geometry_mode,  # what ran (forward may fall back)
           "mean_pixel": float(np.asarray(img, np.float64)[..., :3].mean()), "settings": settings}
    r.close()
    return out


def run_pygfx(cfg) -> dict:
    import numpy as np
    import pygfx as gfx
    import wgpu

    from .orbit_scenes import orbit_view, pygfx_scene

    w, h = cfg["size"]
    device = gfx.renderers.wgpu.get_shared().device
    target = gfx.Texture(dim=2, size=(w, h, 1), format="rgba8unorm", usage=wgpu.TextureUsage.COPY_SRC)
    renderer = gfx.renderers.WgpuRenderer(target, pixel_scale=1, ppaa="none")
    scene = pygfx_scene(gfx, cfg)
    yfov, radius, height, look = orbit_view(cfg)
    cam = gfx.PerspectiveCamera(yfov, w / h)
    frames = int(cfg["frames"])

    from pygfx.renderers.wgpu.engine.update import ensure_wgpu_object

    def frame(i):
        cam.local.position = orbit_eye(i, frames, radius, height)
        cam.look_at(look)
        renderer.render(scene, cam)
        tex = ensure_wgpu_object(target)
        data = device.queue.read_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
                                         {"offset": 0, "bytes_per_row": w * 4, "rows_per_image": h}, (w, h, 1))
        return np.frombuffer(data, np.uint8).reshape(h, w, 4)

    img = frame(0)
    first, first_cpu = time.perf_counter() - T0, cpu_s()
    for i in range(int(cfg.get("warmup", 2))):
        frame(i + 1)
    t, c = time.perf_counter(), cpu_s()
    for i in range(frames):
        img = frame(i)
    wall, cpu = time.perf_counter() - t, cpu_s() - c
    return {"engine": "pygfx", "pygfx": gfx.__version__, "first_frame_s": round(first, 3),
            "first_frame_cpu_s": round(first_cpu, 3),
            "fps": round(frames / wall, 3), "frame_ms": round(wall / frames * 1e3, 2),
            "cpu_ms_per_frame": round(cpu / frames * 1e3, 2), "mean_pixel": float(img[..., :3].mean()) / 255.0}


def main(argv=None) -> int:
    cfg = json.loads((sys.argv[1:] if argv is None else argv)[0])
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    try:
        res = run_pygfx(cfg) if cfg.get("engine") == "pygfx" else run_benzin(cfg)
    except BaseException as exc:  # noqa: BLE001 - one failed job is a row with its error
        res = {"engine": cfg.get("engine"), "error": f"{type(exc).__name__}: {str(exc).strip()[:400]}"}
    print("BENCH_JSON " + json.dumps(res), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
