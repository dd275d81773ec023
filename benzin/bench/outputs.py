"""The outputs suite: what each set of outputs costs (GPU per frame, read-back and decode on the CPU).

Scene A (192 lights, or ``--lights N``; sky) with compute lighting, one renderer per geometry path
(``--outputs-geometry``, default raster, visibility, compute: where ids and depth come from differs),
one plan per set:

- ``color``: the display image (the plan of every other suite);
- ``depth``: depth only -- the plan is the geometry pass and ``depth.linear``, no lighting or tonemap;
- ``ids``: instance + semantic (the G-buffer's ids target on the raster path);
- ``all``: every output of render/outputs.py.

GPU time comes from the renderer's pass timestamps (``gpu_total_ms``, ``gpu_pass_ms``), as in the
other suites; ``readback_ms`` is the median wall time of ``Renderer.read(outputs)`` after a frame
(synchronous copy to host + numpy decoding), over ``READBACK_FRAMES`` frames (fewer with --frames).
"""

from __future__ import annotations

import time

from . import scenes as S
from .runner import make_renderer, new_device, say
from .timing import measure, p, stats

OUTPUT_SETS = {
    "color": ("color",),
    "depth": ("depth",),
    "ids": ("instance", "semantic"),
    "all": ("color", "hdr", "alpha", "depth", "range", "normal", "normal_camera", "albedo", "roughness", "metallic",
            "instance", "semantic"),
}
READBACK_FRAMES = 10


def _readback(renderer, spec, names, frames: int) -> dict:
    times = []
    for _ in range(frames):
        renderer.render(spec.world, spec.camera, outputs=names)
        t0 = time.perf_counter()
        arrays = renderer.read(names)
        times.append((time.perf_counter() - t0) * 1e3)
    return {"readback_ms": stats(times), "output_bytes": int(sum(a.nbytes for a in arrays.values())),
            "live_passes": list(renderer.plan.live_passes)}


def run_outputs(opts, assets) -> list:
    """One device; per geometry path one renderer for every set (the plan is rebuilt per set)."""
    lights = opts.lights[0] if opts.lights else 192
    try:
        dev = new_device()
        spec = S.scene_a(lights, assets)
    except Exception as exc:  # noqa: BLE001  (reported as one row, as run_config does)
        return [{"label": "outputs", "set": "-", "outputs": [], "error": f"{type(exc).__name__}: {exc}"}]
    return [row for g in opts.output_geometries for row in _run_geometry(opts, dev, spec, lights, g)]


def _run_geometry(opts, dev, spec, lights, geometry) -> list:
    out = []
    try:
        r = make_renderer(dev, opts.size, lighting="compute", geometry=geometry)
    except Exception as exc:  # noqa: BLE001
        return [{"label": f"outputs {geometry}", "set": "-", "geometry": geometry, "outputs": [],
                 "error": f"{type(exc).__name__}: {exc}"}]
    for label, names in OUTPUT_SETS.items():
        try:
            res = measure(r, spec, frames=opts.frames, warmup=opts.warmup, sync_frames=opts.sync_frames,
                          budget_s=opts.budget_s, outputs=names)
            res.update(_readback(r, spec, names, min(READBACK_FRAMES, max(2, opts.frames))))
        except Exception as exc:  # noqa: BLE001
            res = {"error": f"{type(exc).__name__}: {exc}"}
        res.update({"label": f"outputs {geometry} {label}", "outputs": list(names), "set": label,
                    "geometry": geometry, "light_count": lights})
        say(opts, f"  outputs {geometry} {label}: gpu {p(res, 'gpu_total_ms', 'median')} ms, "
                  f"read-back {p(res, 'readback_ms', 'median')} ms")
        out.append(res)
    r.close()
    return out
