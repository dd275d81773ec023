"""The bench toolkit: options, a fresh device per configuration, and ``run_config``, which builds one
scene, measures it (``timing.measure``) and turns any failure into an ``error`` entry.

Every suite (``suites``, ``knobs``, ``peer``) builds on this module; it imports none of them.
"""

from __future__ import annotations

import gc
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from .timing import measure, p

MODES = ("compute", "fragment")
ALL = ("A", "B", "C", "lights", "knobs", "shadows", "instances", "animation")


@dataclass
class Options:
    scenes: tuple = ALL
    size: tuple = (1920, 1080)
    frames: int = 200
    warmup: int = 20
    sync_frames: int | None = None
    budget_s: float = 20.0  # per configuration, pipelined phase (the synced phase gets half)
    assets: object = "auto"
    lights: tuple | None = None  # override the light counts of A and C (e.g. (6,) for the smoke test)
    modes: tuple = MODES
    peer: str | None = None
    peer_timeout_s: float = 120.0
    out: Path = Path("bench-out")
    plots: bool = True
    quiet: bool = False
    geometry_scale: float = 1.0  # the geometry suite's field and instance counts (CPU smoke runs: 0.01)
    knobs: tuple | None = None  # the knob suite's knobs to run (None: all, antialias and shadows included;
                                # "shadow": every shadow knob)
    repeats: int = 3  # orbit: interleaved runs per engine
    output_geometries: tuple = ("raster", "visibility", "compute")  # the outputs suite's geometry paths
    log: list = field(default_factory=list)


def say(opts, msg):
    if not opts.quiet:
        print(msg, flush=True)


def new_device():
    from ..gpu.device import Device

    return Device.create()


def make_renderer(device, size, **settings):
    from ..render.renderer import Renderer
    from ..render.settings import RenderSettings

    t0 = time.perf_counter()
    r = Renderer(device, size, RenderSettings(**settings), timers=True)
    r._bench_create_s = time.perf_counter() - t0
    return r


def run_config(opts, label, build, settings=None, per_frame=None, want_hdr=False, frames=None, capture=False,
               min_frames: int = 3) -> dict:
    """Build the scene (fresh device), measure it; an exception becomes an ``error`` entry."""
    settings = settings or {}
    t0 = time.perf_counter()
    try:
        dev = new_device()
        dev_s = time.perf_counter() - t0
        spec = build()
        r = make_renderer(dev, opts.size, **settings)
        res = measure(r, spec, frames=frames or opts.frames, warmup=opts.warmup, sync_frames=opts.sync_frames,
                      budget_s=opts.budget_s, per_frame=per_frame and (lambda i: per_frame(spec.world, i)),
                      want_hdr=want_hdr, min_frames=min_frames)
        if capture:  # the last frame's images (camera and scene are static), kept out of the JSON
            out = r.render(spec.world, spec.camera, want_hdr=True)
            res["_images"] = (r.read_hdr(), out.read())
        res["device_create_s"] = round(dev_s, 4)
        res["renderer_create_s"] = round(r._bench_create_s, 4)
        res["scene"] = spec.info()
        res["settings"] = dict(settings)
        res["label"] = label
        say(opts, f"  {label}: gpu {p(res, 'gpu_total_ms', 'median')} ms (p95 {p(res, 'gpu_total_ms', 'p95')}), "
                  f"cpu {p(res, 'cpu_encode_ms', 'median')} ms, synced {p(res, 'wall_synced_ms', 'median')} ms, "
                  f"first frame {res['first_frame_s']:.2f} s, {res['frames_timed']} timed")
        return res
    except Exception as exc:  # one broken configuration must not end the run
        say(opts, f"  {label}: ERROR {type(exc).__name__}: {exc}")
        return {"label": label, "settings": dict(settings), "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(limit=6)}
    finally:
        gc.collect()
