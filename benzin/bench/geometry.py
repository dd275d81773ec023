"""``benzin bench --scene geometry``: the geometry stage of raster / visibility / compute side by side.

Scenes: A (the thesis's light scene, ~40k triangles), B (>= 1M triangles), a 10M-triangle field of
dense spheres and many small instances (50,000 cubes, one entity each), each at ``--size`` and at
twice it (1080p -> 4K). The geometry stage is the GPU time of the passes before the lighting: the
raster G-buffer (``gbuffer``), the hardware visibility pass + resolve (``vis.raster`` + ``vis.resolve``)
or the compute rasterizer + resolve (``vis.compute`` [+ ``vis.masked``] + ``vis.resolve``). For each
scene and size the compute path's ids are compared with the hardware visibility pass's
(raster/compare.py): the share of pixels that differ, and how many of those are neither on an edge
nor a depth tie. The 1e7-instance case (a 12-triangle cube) bypasses the ECS (geometry_direct.py) and
times the hardware vis pass and the compute rasterizer alone. Results: ``geometry`` in results.json,
a table in results.md.
"""

from __future__ import annotations

import time

import numpy as np

from ..render.raster.compare import difference, frame_ids
from . import scenes as S
from .runner import make_renderer, new_device, run_config, say
from .timing import p

MODES = ("raster", "visibility", "compute")
STAGE_PASSES = ("gbuffer", "vis.raster", "vis.compute", "vis.masked", "vis.resolve")
FIELD_TRIANGLES = 10_000_000
MANY_INSTANCES = 50_000
DIRECT_INSTANCES = 10_000_000  # geometry_direct.py: draw records from numpy, no ECS


def scene_field(min_triangles: int = FIELD_TRIANGLES) -> S.SceneSpec:
    """A field of 256x512 UV spheres (262,144 triangles each) instanced to ``min_triangles``."""
    from ..scene import ModelInstance, PerspectiveCamera, Transform, World, uv_sphere
    from ..scene.model import Material

    t0 = time.perf_counter()
    world = World()
    cam = PerspectiveCamera(yfov=np.radians(50.0), aspect=16 / 9, znear=0.05)
    prim = uv_sphere(0.5, 256, 512)
    model = S.single_mesh_model(prim, "dense sphere", Material(name="sphere", base_color_factor=(0.8, 0.8, 0.8, 1.0)))
    per = S.model_triangles(model)
    n = -(-min_triangles // per)
    side = int(np.ceil(np.sqrt(n)))
    for k in range(n):
        i, j = k % side, k // side
        world.create_entity(Transform(translation=np.array([(i - (side - 1) / 2) * 1.2, 0.5, -j * 1.2])),
                            ModelInstance(model))
    cam.look_at((0.0, 2.5, 4.0), (0.0, 0.5, -side * 0.6))
    spec = S.SceneSpec(f"field {n} x {per:,}", world, cam, 0, [("uv sphere 256x512", "procedural")], n * per)
    spec.load_s = time.perf_counter() - t0
    return spec


def scene_builders(assets, scale: float = 1.0):
    tris, inst = max(1, int(FIELD_TRIANGLES * scale)), max(1, int(MANY_INSTANCES * scale))
    b_tris = int(S.B_MIN_TRIANGLES * min(scale, 1.0))
    return {"A": lambda: S.scene_a(6, assets), "B": lambda: S.scene_b(6, assets, min_triangles=b_tris),
            f"field {tris:,} tris": lambda: scene_field(tris), f"{inst:,} instances": lambda: S.scene_instances(inst)}


def stage_ms(res: dict) -> float | None:
    vals = [p(res, "gpu_pass_ms", k, "median") for k in STAGE_PASSES]
    vals = [v for v in vals if v is not None]
    return round(sum(vals), 4) if vals else None


def pixel_difference(spec, size) -> dict:
    """The compute path's ids against the hardware visibility pass's, on one frame of ``spec``."""
    r = make_renderer(new_device(), size, geometry="visibility", lighting="compute")
    r.keep_gbuffer = True
    r.render(spec.world, spec.camera)
    a = frame_ids(r)
    r.settings.geometry = "compute"
    r.render(spec.world, spec.camera)
    b = frame_ids(r)
    d = difference(*a, *b)
    d["depth_compared"] = a[1] is not None
    r.close()
    return d


def run_geometry(opts, assets) -> list:
    out = []
    sizes = [tuple(opts.size), (opts.size[0] * 2, opts.size[1] * 2)]
    for name, build in scene_builders(assets, opts.geometry_scale).items():
        for size in sizes:
            o = type(opts)(**{**vars(opts), "size": size})
            row = {"scene_id": name, "size": list(size), "modes": {}}
            spec = None
            for mode in MODES:
                res = run_config(o, f"geometry {name} {size[0]}x{size[1]} {mode}", build,
                                 {"geometry": mode, "lighting": "compute"})
                row["modes"][mode] = {"stage_ms": stage_ms(res), "gpu_total_ms": p(res, "gpu_total_ms", "median"),
                                      "passes": {k: v.get("median") for k, v in res.get("gpu_pass_ms", {}).items()},
                                      "triangles": res.get("triangles"), "frames_timed": res.get("frames_timed"),
                                      "error": res.get("error")}
            try:
                spec = build()
                row["pixels"] = pixel_difference(spec, size)
            except Exception as exc:  # noqa: BLE001 - one broken comparison must not end the run
                row["pixels"] = {"error": f"{type(exc).__name__}: {exc}"}
            say(opts, f"  geometry {name} {size[0]}x{size[1]}: " + ", ".join(
                f"{m} {v['stage_ms']}" for m, v in row["modes"].items()) + f" ms; pixels {row['pixels']}")
            out.append(row)
    count = max(1, int(DIRECT_INSTANCES * opts.geometry_scale))
    for size in sizes:
        out.append(direct_row(opts, count, size))
    return out


def direct_row(opts, count, size) -> dict:
    """The 1e7-instance row: hardware vis pass and compute rasterizer alone (no resolve, no lighting)."""
    from .geometry_direct import run_direct_instances

    row = {"scene_id": f"{count:,} instances (direct)", "size": list(size), "modes": {}}
    try:
        res = run_direct_instances(new_device(), count, size, frames=min(opts.frames, 30))
        for mode, name in (("visibility", "vis.raster"), ("compute", "vis.compute")):
            row["modes"][mode] = {"stage_ms": p(res, "gpu_pass_ms", name, "median"), "triangles": res["triangles"],
                                  "passes": {name: p(res, "gpu_pass_ms", name, "median")}}
        row["modes"]["raster"] = {"stage_ms": None, "triangles": res["triangles"]}
        row["pixels"] = res["pixels"]
    except Exception as exc:  # noqa: BLE001
        row["modes"] = {m: {"stage_ms": None, "error": f"{type(exc).__name__}: {exc}"} for m in MODES}
        row["pixels"] = {"error": f"{type(exc).__name__}: {exc}"}
    say(opts, f"  geometry {row['scene_id']} {size[0]}x{size[1]}: " + ", ".join(
        f"{m} {v['stage_ms']}" for m, v in row["modes"].items()) + f" ms; pixels {row['pixels']}")
    return row
