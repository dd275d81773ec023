"""The benchmark suites (scenes A/B/C, lighting variants, instances, animation) and the one entry point ``run``.

Each configuration gets a fresh Device and Renderer, so its first frame really is cold (pipeline
and shader caches are per device) and no state leaks between configurations.
"""

from __future__ import annotations

import gc
import json
import platform
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from . import scenes as S
from .timing import measure, p

A_LIGHTS = (192, 6)
C_LIGHTS = (0, 6, 192, 1000, 10000)
INSTANCE_COUNTS = (10, 100, 1000, 10000)
MODES = ("compute", "fragment")
ALL = ("A", "B", "C", "knobs", "instances", "animation")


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


def run_config(opts, label, build, settings=None, per_frame=None, want_hdr=False, frames=None, capture=False) -> dict:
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
                      want_hdr=want_hdr)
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


def run_lights(opts, scene: str, counts, assets) -> list:
    out = []
    for n in counts:
        for mode in opts.modes:
            build = (lambda n=n: S.scene_a(n, assets)) if scene != "B" else (lambda n=n: S.scene_b(n, assets))
            res = run_config(opts, f"{scene} {n} lights {mode}", build, {"lighting": mode})
            res.update({"scene_id": scene, "light_count": n, "mode": mode})
            out.append(res)
    return out


def lighting_decision(results) -> dict:
    """Per light count: GPU median of compute vs fragment, and which is faster."""
    table = {}
    for r in results:
        if "error" in r or r.get("scene_id") not in ("A", "C"):
            continue
        table.setdefault(r["light_count"], {})[r["mode"]] = p(r, "gpu_total_ms", "median")
    out = {}
    for n, modes in sorted(table.items()):
        c, f = modes.get("compute"), modes.get("fragment")
        faster = None if c is None or f is None else ("compute" if c <= f else "fragment")
        out[str(n)] = {"compute_ms": c, "fragment_ms": f, "faster": faster,
                       "speedup": round(max(c, f) / min(c, f), 3) if faster and min(c, f) > 0 else None}
    votes = [v["faster"] for v in out.values() if v["faster"]]
    overall = max(set(votes), key=votes.count) if votes else None
    return {"per_light_count": out, "recommended_default": overall}


def run_instances(opts) -> list:
    out = []
    for n in INSTANCE_COUNTS:
        for dynamic in (False, True):
            label = f"instances {n} {'dynamic' if dynamic else 'static'}"
            res = run_config(opts, label, lambda n=n, d=dynamic: S.scene_instances(n, d), {"lighting": "compute"},
                             per_frame=S.animate_transforms if dynamic else None,
                             frames=min(opts.frames, 100))
            res.update({"instances": n, "dynamic": dynamic})
            out.append(res)
    return out


def environment_info(device) -> dict:
    import numpy
    import wgpu

    info = {"python": sys.version.split()[0], "platform": platform.platform(), "wgpu": wgpu.__version__,
            "numpy": numpy.__version__}
    try:
        info["adapter"] = dict(device.info)
    except Exception:  # noqa: BLE001
        pass
    try:
        import pygfx

        info["pygfx"] = pygfx.__version__
    except Exception:  # noqa: BLE001
        info["pygfx"] = None
    return info


def run(opts: Options) -> dict:
    """Run the selected suites, write ``results.json``, ``results.md`` and plots into ``opts.out``."""
    from . import report

    t_start = time.perf_counter()
    out_dir = Path(opts.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    assets = S.resolve_assets(opts.assets)
    dev = new_device()
    results = {"meta": {"size": list(opts.size), "frames": opts.frames, "warmup": opts.warmup,
                        "assets": str(assets) if assets else "bundled only (DamagedHelmet + procedural)",
                        "scenes": list(opts.scenes), "started": time.strftime("%Y-%m-%d %H:%M:%S"),
                        "device": dev.name, "backend": dev.backend, "timer_mode": "gpu" if dev.has("timestamp-query") else "cpu",
                        "env": environment_info(dev)}}
    del dev
    say(opts, f"benzin bench on {results['meta']['device']} ({results['meta']['backend']}), "
              f"{opts.size[0]}x{opts.size[1]}, assets: {results['meta']['assets']}")
    light_runs = []
    if "A" in opts.scenes or "C" in opts.scenes:
        counts = list(opts.lights) if opts.lights else sorted(set((A_LIGHTS if "A" in opts.scenes else ()) +
                                                                  (C_LIGHTS if "C" in opts.scenes else ())))
        say(opts, f"scene A/C: lights {counts}, lighting {list(opts.modes)}")
        light_runs = run_lights(opts, "C" if "C" in opts.scenes else "A", counts, assets)
        for r in light_runs:  # A: the thesis's 6 and 192 lights; C: the scaling series (holds A's rows too)
            r["scene_id"] = "A" if r.get("light_count") in A_LIGHTS or opts.lights else "C"
        results["scenes_AC"] = light_runs
        results["lighting_decision"] = lighting_decision(light_runs)
    if "B" in opts.scenes:
        say(opts, "scene B: heavy geometry")
        b_lights = list(opts.lights[:1]) if opts.lights else [192]
        results["scene_B"] = run_lights(opts, "B", b_lights, assets)
    if "knobs" in opts.scenes:
        from .knobs import run_knobs

        say(opts, "knobs: quality against GPU time")
        results["knobs"] = run_knobs(opts, assets)
    if "instances" in opts.scenes:
        say(opts, "instances: CPU encode scaling")
        results["instances"] = run_instances(opts)
    if "animation" in opts.scenes:
        from .animation import run_animation

        say(opts, "animation: CPU time per frame to animate skinned characters")
        results["animation"] = run_animation(opts)
    if opts.peer:
        from .peer import run_peer

        say(opts, f"peer: {opts.peer}")
        results["peer"] = run_peer(opts, assets, light_runs)
    results["meta"]["total_s"] = round(time.perf_counter() - t_start, 2)
    (out_dir / "results.json").write_text(json.dumps(results, indent=1, default=str))
    md = report.markdown(results)
    notes = report.plots(results, out_dir) if opts.plots else ["plots disabled (--no-plots)"]
    md += "\n" + "\n".join(f"- {n}" for n in notes) + "\n"
    (out_dir / "results.md").write_text(md)
    say(opts, f"wrote {out_dir / 'results.json'}, {out_dir / 'results.md'} ({results['meta']['total_s']} s)")
    return results
