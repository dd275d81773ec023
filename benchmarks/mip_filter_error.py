"""Error of the per-adapter mip filter and mip selection against a supersampled reference (issue 21's knobs).

DamagedHelmet (the orbit job's scene, brighter so texture detail shows), 4 orbit views at SIZE: each
``mip_filter`` setting renders at SIZE, with the core samples' mip chosen from the given gradients
(``texture_pins="off"``: textureSampleGrad) and from implicit derivatives (``texture_pins="on"``: pinned sites
in the material window, textureSample, gpu/texture_pins.py); the reference renders the same view at 4x4
SIZE with trilinear filtering from the given gradients and is box-filtered down (16 samples a pixel). Errors are
on the tonemapped sRGB output in 1/255 steps: RMSE over helmet pixels, the 99th percentile and the maximum.

    python benchmarks/mip_filter_error.py [--size 256] [--out DIR]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--views", type=int, default=4)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)

    from benzin.bench.orbit_job import orbit_eye
    from benzin.bench.scenes import fit_transform
    from benzin.gpu.device import Device
    from benzin.render.api.default_scene import asset_path
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings
    from benzin.scene import DirectionalLight, ModelInstance, PerspectiveCamera, World, load_model
    from benzin.scene.diagnostics import quiet

    dev = Device.create()
    with quiet():
        model = load_model(asset_path("DamagedHelmet.glb"))
    world = World()
    world.create_entity(fit_transform(model, (0.0, 0.0, 0.0), 2.0), ModelInstance(model))
    world.create_entity(DirectionalLight((1.0, 0.96, 0.9), 6.0, (-0.4, -0.8, -0.45)))
    n, ss = a.size, 4

    def render(size, mode, view):
        mip_filter, _, pins = mode.partition("/")
        r = Renderer(dev, (size, size), RenderSettings(ambient=0.4, mip_filter=mip_filter,
                                                       texture_pins=pins or "auto"), timers=False)
        cam = PerspectiveCamera(yfov=math.radians(40.0), aspect=1.0, znear=0.05)
        cam.look_at(orbit_eye(view, a.views), (0.0, 0.0, 0.0))
        img = np.asarray(r.render(world, cam).read(), np.float64)[..., :3]
        r.close()
        return img

    per = {m: [] for m in ("linear/off", "linear/on", "nearest/off", "nearest/on", "point/off")}
    for v in range(a.views):
        ref = render(n * ss, "linear/off", v).reshape(n, ss, n, ss, 3).mean(axis=(1, 3))
        mask = ref.max(axis=2) > 0  # helmet pixels (the background is black)
        for mode in per:
            d = np.abs(render(n, mode, v) - ref)[mask]
            per[mode].append(d)
    res = {"size": n, "supersampling": ss * ss, "views": a.views, "adapter": dev.name, "errors_255": {}}
    for mode, ds in per.items():
        d = np.concatenate(ds)
        res["errors_255"][mode] = {"rmse": round(float(np.sqrt(np.mean(d * d))), 3),
                                   "p99": round(float(np.percentile(d, 99)), 2), "max": round(float(d.max()), 1)}
    print(json.dumps(res, indent=1))
    if a.out:
        Path(a.out).mkdir(parents=True, exist_ok=True)
        (Path(a.out) / "mip_filter_error.json").write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
