"""``benzin bench --scene lights``: clustered lighting against the light count.

- **field**: the constant-overlap field (light_scenes.py) at 1k / 10k / 100k / 1M lights, compute and
  fragment lighting: GPU ms per pass (clusters.count and clusters.fill assign the lights, clusters.scan
  builds the cluster offsets, lighting shades), the lights-per-pixel statistics of the last frame.
- **scene C** (scene A with N lights) at 0 ... 100,000 lights, the same numbers.
- **light loop**: the field's smallest and largest count with RenderSettings.light_loop "direct" and
  "compacted" (the per-adapter default in render/clusters.py comes from these rows).
- **moving**: the 1M field with every light moved from numpy each frame.
- **one point**: 1M lights at one point (every pixel near it shades all of them: exact, and as slow as that is).
- **cutoff**: unranged lights (every light reaches every pixel) with the irradiance cutoff knob:
  error against the exact image (cutoff 0) against GPU time.
- **upload**: CPU ms to pack and upload a 1M-light PointLightArray (all fields, positions only, nothing).

The suite shares one device (pipelines compile once; first-frame times are not its subject) and gives
each configuration a fresh renderer; frames and budget are capped (30 timed frames or 1 s each) so the
whole suite stays near a minute on an H100.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from . import light_scenes as L
from . import scenes as S
from ..render.clusters import ClusterGrid, cluster_memory, default_light_loop, light_capacity
from .knobs import image_errors
from .runner import make_renderer, new_device, say
from .timing import measure, p

FIELD_COUNTS = (1_000, 10_000, 100_000, 1_000_000)
C_COUNTS = (0, 6, 192, 1_000, 10_000, 100_000)
CUTOFF_LIGHTS = 1_000
CUTOFFS = (0.0, 0.01, 0.1, 1.0)
UPLOAD_LIGHTS = 1_000_000
CLUSTER_PASSES = ("clusters.count", "clusters.scan", "clusters.fill")


def _pass_ms(res, name):
    return p(res, "gpu_pass_ms", name, "median")


def summarize(res) -> dict:
    """The GPU numbers the issue asks for, from one measured configuration."""
    parts = {n: _pass_ms(res, n) for n in CLUSTER_PASSES + ("lighting",)}
    known = [v for v in parts.values() if v is not None]
    return {"assign_ms": _sum(parts["clusters.count"], parts["clusters.fill"]), "build_ms": parts["clusters.scan"],
            "shading_ms": parts["lighting"], "lighting_total_ms": round(sum(known), 4) if known else None,
            "frame_gpu_ms": p(res, "gpu_total_ms", "median")}


def _sum(*values):
    return None if any(v is None for v in values) else round(sum(values), 4)


def run_one(opts, dev, label, build, settings, per_frame=None, capture=False, frames=None) -> dict:
    """One configuration on a fresh renderer; adds the cluster statistics and the light upload of its last frame."""
    t0 = time.perf_counter()
    try:
        spec = build()
        # the deferred lighting pass's suite, over the clusters (llvmpipe's "auto" takes the light window for up
        # to 256 lights: the clusters would not be measured there)
        r = make_renderer(dev, opts.size, **{"geometry": "raster", "light_loop": default_light_loop(dev), **settings})
        res = measure(r, spec, frames=frames or min(opts.frames, 30), warmup=min(opts.warmup, 3),
                      sync_frames=min(opts.sync_frames or 3, 3), budget_s=min(opts.budget_s, 1.0),
                      per_frame=per_frame and (lambda i: per_frame(spec.world, i)))
        if capture:
            r.render(spec.world, spec.camera, want_hdr=True)
            res["_images"] = (r.read_hdr(), r.render(spec.world, spec.camera).read())
        if r.lights.count:
            r.cluster_stats = True
            r.render(spec.world, spec.camera)
            res["light_stats"] = r.cluster_statistics()
        res.update({"label": label, "settings": dict(settings), "scene": spec.info(), "summary": summarize(res),
                    "last_upload": dict(r.lights.last_upload), "wall_s": round(time.perf_counter() - t0, 2)})
        r.close()
        st = res.get("light_stats", {})
        say(opts, f"  {label}: lighting+culling {res['summary']['lighting_total_ms']} ms, frame "
                  f"{res['summary']['frame_gpu_ms']} ms, lights/pixel {st.get('lights_mean', 0):.1f} "
                  f"(candidates {st.get('candidates_mean', 0):.1f})")
        return res
    except Exception as exc:  # noqa: BLE001  one broken configuration must not end the run
        say(opts, f"  {label}: ERROR {type(exc).__name__}: {exc}")
        return {"label": label, "settings": dict(settings), "error": f"{type(exc).__name__}: {exc}"}


def run_upload(device, count: int = UPLOAD_LIGHTS, repeats: int = 7) -> dict:
    """CPU ms of LightBuffer.update for a PointLightArray of ``count`` lights: fresh, all fields
    changed, positions only (split on the GPU: extraction/light_split.py), nothing changed (medians).
    Each update starts with the GPU idle (the previous one's work finished), so it is measured alone:
    ``median_ms`` wall, ``cpu_ms`` process CPU time (every thread: the packing pool's, and on a CPU
    adapter such as lavapipe the driver's too), the bytes uploaded."""
    from ..render.extraction import LightBuffer
    from ..scene import Transform, World
    from ..scene.transforms import update as update_transforms

    world = World()
    world.create_entity(Transform(), L.field_lights(count))
    ts = update_transforms(world)
    lb = LightBuffer(device)
    arr = next(a for _, a in world.get_component(L.PointLightArray))

    def timed(change):
        wall, cpu, done = [], [], []
        for _ in range(repeats):
            change()
            lb.buffer.read(np.uint8, 0, 16)  # waits for the GPU (a mapped read-back)
            t0, c0 = time.perf_counter(), time.process_time()
            lb.update(world, ts, 0.0)
            wall.append((time.perf_counter() - t0) * 1e3)
            cpu.append((time.process_time() - c0) * 1e3)
            # until the GPU has done it too: the position split's dispatch (and on a CPU adapter the copy)
            # runs after update() returns; done_ms counts it (plus one 16-byte read-back)
            lb.buffer.read(np.uint8, 0, 16)
            done.append((time.perf_counter() - t0) * 1e3)
        return {"median_ms": round(statistics.median(wall), 3), "max_ms": round(max(wall), 3),
                "cpu_ms": round(statistics.median(cpu), 3), "done_ms": round(statistics.median(done), 3),
                "bytes": lb.last_upload["bytes"]}

    t0 = time.perf_counter()
    lb.update(world, ts, 0.0)
    first = round((time.perf_counter() - t0) * 1e3, 3)
    rng = np.random.default_rng(2)
    res = {"lights": count, "first_ms": first,
           "all_fields": timed(lambda: arr.touch()),
           "positions": timed(lambda: setattr(arr, "positions", arr.positions + rng.normal(0, 1e-3, (1, 3)))),
           "unchanged": timed(lambda: None)}
    lb.release()
    return res


def run_lights_suite(opts) -> dict:
    field = list(opts.lights) if opts.lights else list(FIELD_COUNTS)
    c_counts = list(opts.lights) if opts.lights else list(C_COUNTS)
    out = {"field": [], "light_loop": [], "scene_C": [], "moving": [], "one_point": [], "cutoff": [],
           "overlap": L.OVERLAP,
           "memory": cluster_memory(ClusterGrid(*opts.size), light_capacity(max(field)))}
    assets = S.resolve_assets(opts.assets)
    dev = new_device()
    say(opts, f"lights: field {field}, scene C {c_counts}, lighting {list(opts.modes)}")
    for n in field:
        for mode in opts.modes:
            res = run_one(opts, dev, f"field {n:,} {mode}", lambda n=n: L.field_scene(n), {"lighting": mode})
            out["field"].append({**res, "lights_n": n, "mode": mode})
    for n in sorted({min(field), max(field)}):
        for loop in ("direct", "compacted"):
            res = run_one(opts, dev, f"field {n:,} compute, {loop} loop", lambda n=n: L.field_scene(n),
                          {"lighting": "compute", "light_loop": loop})
            out["light_loop"].append({**res, "lights_n": n, "mode": "compute", "light_loop": loop})
    for n in c_counts:
        for mode in opts.modes:
            res = run_one(opts, dev, f"C {n:,} {mode}", lambda n=n: S.scene_a(n, assets), {"lighting": mode})
            out["scene_C"].append({**res, "lights_n": n, "mode": mode})
    moving = max(field)
    res = run_one(opts, dev, f"field {moving:,} moving", lambda: L.field_scene(moving), {"lighting": "compute"},
                  per_frame=L.move_field)
    out["moving"].append({**res, "lights_n": moving, "mode": "compute"})
    res = run_one(opts, dev, f"{moving:,} lights at one point", lambda: L.one_point_scene(moving),
                  {"lighting": "compute"}, frames=min(opts.frames, 10))
    out["one_point"].append({**res, "lights_n": moving, "mode": "compute"})
    n_cut = min(CUTOFF_LIGHTS, max(field))
    ref = None
    for cutoff in CUTOFFS:
        res = run_one(opts, dev, f"field {n_cut:,} unranged, cutoff {cutoff}",
                      lambda: L.field_scene(n_cut, ranged=False), {"lighting": "compute", "light_cutoff": cutoff},
                      capture=True, frames=min(opts.frames, 10))
        images = res.pop("_images", None)
        if cutoff == 0.0:
            ref = images
        res["errors"] = image_errors(ref, images, opts.size) if ref is not None and images is not None else None
        out["cutoff"].append({**res, "cutoff": cutoff, "lights_n": n_cut})
    out["upload"] = run_upload(dev, UPLOAD_LIGHTS if not opts.lights else max(opts.lights))
    up = out["upload"]
    say(opts, f"  upload of {up['lights']:,} lights (wall / CPU ms): all fields {up['all_fields']['median_ms']} / "
              f"{up['all_fields']['cpu_ms']}, positions {up['positions']['median_ms']} / {up['positions']['cpu_ms']}, "
              f"unchanged {up['unchanged']['median_ms']} / {up['unchanged']['cpu_ms']}")
    return out
