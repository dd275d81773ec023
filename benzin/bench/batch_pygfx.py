"""The batch job as a pygfx 0.17 user writes it: ``python -m benzin.bench.batch_pygfx CONFIG.json``.

For each model: ``gfx.load_gltf``, the same environment as benzin (the bundled sky as skybox and
env map of every standard material), then per view: place the camera, ``canvas.draw()`` (render +
read back into numpy), ``imageio`` writes the PNG. Color only: pygfx has no linear-HDR read-back.
Stops after ``budget_s`` of frames (the rate is measured over what ran). Prints one line
``BENCH_JSON {...}``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from .child import run_and_report


def run(cfg) -> dict:
    t0 = time.perf_counter()
    import imageio.v3 as iio
    import numpy as np
    import pygfx as gfx
    from rendercanvas.offscreen import RenderCanvas

    from .peer_pygfx import equirect_to_cube, load_hdr, load_model

    size = int(cfg["size"])
    out = Path(cfg["out"])
    canvas = RenderCanvas(size=(size, size), pixel_ratio=1)
    renderer = gfx.renderers.WgpuRenderer(canvas, pixel_scale=1, ppaa="none")
    cube = gfx.Texture(equirect_to_cube(load_hdr(cfg["hdr"]), 256), dim=2, size=(256, 256, 6), generate_mipmaps=True)
    frames, first_model_end, budget = 0, None, float(cfg.get("budget_s", 20.0))
    start = time.perf_counter()
    for m, job in enumerate(cfg["models"]):
        scene = gfx.Scene()
        scene.add(gfx.Background(None, gfx.BackgroundSkyboxMaterial(map=cube)))
        scene.add(gfx.AmbientLight(intensity=0.03))
        model, _ = load_model(gfx, job["path"])
        scene.add(model)
        for ob in scene.iter():
            mat = getattr(ob, "material", None)
            if isinstance(mat, gfx.MeshStandardMaterial):
                mat.env_map = cube
        folder = out / Path(job["path"]).stem
        folder.mkdir(parents=True, exist_ok=True)
        for v, c in enumerate(job["cameras"]):
            eye, target = np.asarray(c["eye"]), np.asarray(c["target"])
            far = 100.0 * float(np.linalg.norm(eye - target))
            camera = gfx.PerspectiveCamera(c["yfov_deg"], 1.0, depth_range=(c["znear"], far))
            camera.local.position = tuple(eye)
            camera.look_at(tuple(target))
            canvas.request_draw(lambda: renderer.render(scene, camera))
            image = np.asarray(canvas.draw())
            iio.imwrite(folder / f"{v:06d}_color.png", image[..., :3])
            frames += 1
        if m == 0:
            first_model_end = (time.perf_counter(), frames)
        if time.perf_counter() - start > budget:
            break
    end = time.perf_counter()
    steady = None
    if first_model_end and frames > first_model_end[1] and end > first_model_end[0]:
        steady = (frames - first_model_end[1]) / (end - first_model_end[0])
    written = sum(p.stat().st_size for p in out.rglob("*.png"))
    return {"pygfx": gfx.__version__, "frames": frames, "seconds": round(end - t0, 3),
            "frames_per_s": round(frames / (end - t0), 2),
            "steady_frames_per_s": None if steady is None else round(steady, 2),
            "models_done": m + 1, "bytes": written}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    return run_and_report(run, json.loads(Path(argv[0]).read_text()))


if __name__ == "__main__":
    sys.exit(main())
