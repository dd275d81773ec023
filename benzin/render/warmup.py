"""``warmup``: fill benzin's caches before the frames that matter (what ``benzin warmup`` runs).

One frame of the built-in scene (DamagedHelmet, the material spheres, the light grid, the bundled
sky) and of each model given, drawn with the settings given (default: shipped defaults) into the
offscreen output and into a swap-chain format (the window's tonemap variant). On the way the
preprocessed WGSL of every permutation drawn goes to disk, the drivers compile and keep the
pipelines (their caches live in benzin's folder: gpu/driver_cache.py) and the environment's
prefiltered cubes are written. Later processes on this machine then skip that work; no result
changes (tests/render/test_render_caches.py).
"""

from __future__ import annotations

import time
from pathlib import Path

from ..cache import cache_dir
from ..gpu.texture import COPY_SRC, SAMPLED, TARGET, Texture
from .api.default_scene import asset_path, default_scene
from .api.render import auto_camera, world_from_file
from .renderer import Renderer
from .settings import RenderSettings

SWAPCHAIN_FORMAT = "bgra8unorm-srgb"  # what the sandbox's window surface is


def _entries(root: Path | None) -> dict:
    if root is None or not root.is_dir():
        return {}
    out = {}
    for sub in ("wgsl", "env", "driver"):
        files = [f for f in (root / sub).rglob("*") if f.is_file()] if (root / sub).is_dir() else []
        out[sub] = {"files": len(files), "bytes": sum(f.stat().st_size for f in files)}
    return out


def warmup(models=(), size=(64, 64), settings: RenderSettings | None = None, device=None, env=None) -> dict:
    """Render the built-in scene and ``models`` once each; returns what the cache holds before and after."""
    root = cache_dir()
    before = _entries(root)
    t0 = time.perf_counter()
    r = Renderer(device, size, settings or RenderSettings(), timers=False)
    scenes = [("built-in scene", *default_scene(192))]
    for path in models:
        world, _ = world_from_file(path, env=env if env is not None else asset_path("venice_sunset_1k.hdr"))
        scenes.append((str(path), world, auto_camera(world, r.size)))
    window = Texture(r.device, size[0], size[1], SWAPCHAIN_FORMAT, TARGET | SAMPLED | COPY_SRC, label="warmup window")
    drawn = []
    for name, world, camera in scenes:
        r.render(world, camera)  # the offscreen output
        r.render(world, camera, target=window).read()  # the window format; the read waits for the GPU
        drawn.append(name)
    pipelines = r.device.pipelines.count
    shaders = r.device.shaders.stats  # in a fresh process (the CLI's) what these scenes needed, no more
    backend = r.device.backend  # on GL the environment is not kept (render/environment/disk.py says why)
    r.close()  # writes the environment entries still pending
    window.destroy()
    return {"cache": str(root) if root else None, "scenes": drawn, "pipelines": pipelines, "shaders": shaders,
            "backend": backend,
            "seconds": round(time.perf_counter() - t0, 3), "before": before, "after": _entries(root)}
