"""First frames in fresh processes, with an empty and with a warm benzin cache (``--scene firstframe``).

Each run is a new Python process (``python -m benzin.bench.first_frame``) with its own
``BENZIN_CACHE``: ``cold`` gets an empty folder (so the drivers' pipeline caches, which live there
too, are empty: nothing compiled before), ``warm`` the folder the cold run left. The child times
its phases: ``import_s`` (benzin + wgpu + numpy), ``device_s``, ``load_s`` (glTF parse, image decode,
on the worker threads), ``renderer_s``, ``first_render_s`` (graph, shaders, pipelines, uploads, mips,
environment, the frame, a 1-pixel read-back that waits for the GPU) and ``first_frame_s`` = load +
renderer + first render (the bench's definition since the start); then a second model in the same
process (``second_load_s``, ``second_render_s``, ``second_frame_s``). The parent adds
``process_s``: the whole child, interpreter start to exit. Default: DamagedHelmet + the sky at
1920x1080; the second model is BoomBoxWithAxes (shared assets) or the material-sphere grid.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RUNS = ("cold", "warm", "warm")


def child(argv=None) -> dict:
    t0 = time.perf_counter()
    p = argparse.ArgumentParser()
    p.add_argument("--size", default="1920x1080")
    p.add_argument("--model", required=True)
    p.add_argument("--second", default=None)
    p.add_argument("--env", required=True)
    a = p.parse_args(argv)
    import numpy as np  # noqa: F401  (part of what a user's import costs)

    from ..gpu.device import Device
    from ..render.api.render import auto_camera
    from ..render.renderer import Renderer
    from ..scene import Environment, ModelInstance, Transform, World, load_model, sphere_grid_model
    from .sync import PixelSync

    res = {"import_s": time.perf_counter() - t0}
    w, h = (int(x) for x in a.size.lower().split("x"))

    def timed(key, fn):
        t = time.perf_counter()
        value = fn()
        res[key] = round(time.perf_counter() - t, 4)
        return value

    dev = timed("device_s", Device.create)
    sync = PixelSync(dev.wgpu)

    def world_of(model):
        world = World()
        world.create_entity(Transform(), ModelInstance(model))
        world.create_entity(Environment(a.env))
        return world

    model = timed("load_s", lambda: load_model(a.model))
    world = world_of(model)
    r = timed("renderer_s", lambda: Renderer(dev, (w, h)))
    cam = auto_camera(world, (w, h))
    timed("first_render_s", lambda: sync(r.render(world, cam).wgpu))
    res["first_frame_s"] = round(res["load_s"] + res["renderer_s"] + res["first_render_s"], 4)
    second = timed("second_load_s", lambda: load_model(a.second) if a.second else
                   sphere_grid_model(rows=5, cols=5, spacing=0.42, radius=0.17))
    world2 = world_of(second)
    cam2 = auto_camera(world2, (w, h))
    timed("second_render_s", lambda: sync(r.render(world2, cam2).wgpu))
    res["second_frame_s"] = round(res["second_load_s"] + res["second_render_s"], 4)
    res["pipelines"] = dev.pipelines.count
    res["env_from_disk"] = r.envs.loaded_from_disk
    res["wgsl_disk_hits"] = dev.shaders.disk.hits
    res["import_s"] = round(res["import_s"], 4)
    r.close()
    return res


def run_firstframe(opts, assets) -> list:
    from .runner import say
    from .scenes import find_model, hdr_path

    model = find_model(assets, "DamagedHelmet")
    second = find_model(assets, "BoomBoxWithAxes")
    size = f"{opts.size[0]}x{opts.size[1]}"
    cmd = [sys.executable, "-m", "benzin.bench.first_frame", "--size", size, "--model", str(model),
           "--env", str(hdr_path(assets))] + (["--second", str(second)] if second else [])
    root = Path(__file__).resolve().parents[2]
    out = []
    with tempfile.TemporaryDirectory(prefix="benzin-firstframe-") as cache:
        for label in RUNS:
            env = dict(os.environ, BENZIN_CACHE=cache,
                       PYTHONPATH=os.pathsep.join([str(root)] + [x for x in [os.environ.get("PYTHONPATH")] if x]))
            env.pop("PYTHONDONTWRITEBYTECODE", None)  # start from compiled bytecode, as an installed package
            t0 = time.perf_counter()
            run = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
            wall = time.perf_counter() - t0
            if run.returncode != 0:
                say(opts, f"  first frame {label}: ERROR rc {run.returncode}: {run.stderr.strip()[-300:]}")
                out.append({"label": label, "error": run.stderr.strip()[-2000:]})
                continue
            res = json.loads(run.stdout.strip().splitlines()[-1])
            res.update(label=label, process_s=round(wall, 3), size=size, model=str(model),
                       second=str(second) if second else "material sphere grid (procedural)")
            say(opts, f"  first frame {label}: {res['first_frame_s']:.3f} s (load {res['load_s']:.3f}, render "
                      f"{res['first_render_s']:.3f}), second model {res['second_frame_s']:.3f} s, "
                      f"import {res['import_s']:.2f} s, process {wall:.2f} s")
            out.append(res)
    return out


if __name__ == "__main__":
    print(json.dumps(child(sys.argv[1:])))
