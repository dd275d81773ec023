"""The benchmark suites (scenes A/B/C, lighting variants, instances, animation) and the one entry point ``run``.

Each configuration gets a fresh Device and Renderer (``runner.run_config``), so its first frame
really is cold (pipeline and shader caches are per device) and no state leaks between configurations.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from pathlib import Path

from . import scenes as S
from .knobs import run_knobs
from .peer import run_peer
from .runner import Options, new_device, run_config, say
from .timing import p

A_LIGHTS = (192, 6)
C_LIGHTS = (0, 6, 192, 1000, 10000)
INSTANCE_COUNTS = (10, 100, 1000, 10000)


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


def run_cpu_side(opts, assets, results):
    """Issue #17's suites: frame CPU cost, moving objects, read-back frames/s, first frames."""
    from . import cpu_side
    from .first_frame import run_firstframe
    from .readback_bench import run_readback

    suites = (("cpu", "frame CPU cost of static scenes", lambda: cpu_side.run_cpu(opts, assets)),
              ("transforms", "moving many objects", lambda: cpu_side.run_transforms(opts)),
              ("readback", "frames/s with read-back", lambda: run_readback(opts, assets)),
              ("firstframe", "first frames in fresh processes", lambda: run_firstframe(opts, assets)))
    for key, what, fn in suites:
        if key in opts.scenes:
            say(opts, f"{key}: {what}")
            results[key] = fn()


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
                        "device": dev.name, "backend": dev.backend,
                        "timer_mode": "gpu" if dev.has("timestamp-query") else "cpu",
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
    if "lights" in opts.scenes:
        from .lights import run_lights_suite

        say(opts, "lights: clustered shading against the light count")
        results["lights"] = run_lights_suite(opts)
    if "knobs" in opts.scenes:
        from .shadow_bench import run_shadow_knobs

        say(opts, "knobs: quality against GPU time")
        plain = [k for k in (opts.knobs or ()) if not k.startswith("shadow")]
        if not opts.knobs or plain:
            results["knobs"] = run_knobs(opts, assets, knobs=plain or None)
            if not opts.knobs or "antialias" in plain:
                from .antialias import run_antialias

                results["knobs"]["antialias"] = run_antialias(opts, assets, opts.lights[0] if opts.lights else 192)
        if not opts.knobs or any(k.startswith("shadow") for k in opts.knobs):
            say(opts, "shadow knobs: GPU time against error from a ray-traced reference")
            results["shadow_knobs"] = run_shadow_knobs(opts, opts.knobs)
    if "shadows" in opts.scenes:
        from .shadow_bench import run_shadow_cost

        say(opts, "shadows: the cost of sun shadows on scene A")
        results["shadows"] = run_shadow_cost(opts, assets)
    if "instances" in opts.scenes:
        say(opts, "instances: CPU encode scaling")
        results["instances"] = run_instances(opts)
    if "geometry" in opts.scenes:
        from .geometry import run_geometry

        say(opts, "geometry: raster / visibility / compute geometry stage")
        results["geometry"] = run_geometry(opts, assets)
    if "animation" in opts.scenes:
        from .animation import run_animation
        from .animation_gpu import run_animation_gpu

        say(opts, "animation: CPU time per frame to animate skinned characters")
        results["animation"] = run_animation(opts)
        say(opts, "animation: the GPU deformation pass and the CPU per frame, characters drawn")
        results["animation_gpu"] = run_animation_gpu(opts)
    if "orbit" in opts.scenes:
        from .orbit import run_orbit

        say(opts, "orbit: DamagedHelmet orbit read back per frame, benzin vs pygfx (fresh process per run)")
        results["orbit"] = run_orbit(opts)
    if "orbit-default" in opts.scenes:
        from .orbit import run_orbit

        lights = opts.lights[0] if opts.lights else None
        say(opts, "orbit-default: the default scene orbited, read back per frame, benzin vs pygfx")
        results["orbit_default"] = run_orbit(opts, job="default", lights=lights)
    if "outputs" in opts.scenes:
        from .outputs import run_outputs

        say(opts, "outputs: GPU and read-back cost of each output set")
        results["outputs"] = run_outputs(opts, assets)
    if "envbuild" in opts.scenes:
        from .env_build import run_envbuild

        say(opts, "envbuild: environment build time and prefilter error against float64")
        results["envbuild"] = run_envbuild(opts)
    run_cpu_side(opts, assets, results)
    if opts.peer:
        say(opts, f"peer: {opts.peer}")
        results["peer"] = run_peer(opts, assets, light_runs)
    results["meta"]["total_s"] = round(time.perf_counter() - t_start, 2)
    (out_dir / "results.json").write_text(json.dumps(results, indent=1, default=str))
    md = report.markdown(results)
    if results.get("envbuild"):
        from .env_build import envbuild_markdown

        md += "\n".join(envbuild_markdown(results["envbuild"])) + "\n"
    if results.get("lights"):
        from .lights_report import markdown as lights_markdown

        md += "\n".join(lights_markdown(results["lights"]))
    notes = report.plots(results, out_dir) if opts.plots else ["plots disabled (--no-plots)"]
    md += "\n" + "\n".join(f"- {n}" for n in notes) + "\n"
    (out_dir / "results.md").write_text(md)
    say(opts, f"wrote {out_dir / 'results.json'}, {out_dir / 'results.md'} ({results['meta']['total_s']} s)")
    return results
