"""Soak run: thousands of frames and hundreds of model loads/unloads in one process, memory flat.

    python tests/soak/soak.py                      # the long run: 3000 frames, 300 loads (~10 min on lavapipe)
    python tests/soak/soak.py --frames 300 --loads 30 --json    # what CI runs (tests/soak/test_soak.py)

One Renderer draws a lit, image-lit scene at a small size. Every cycle loads a textured glTF from disk
(importer, GPU upload), shows it for a few frames, and unloads it; every fourth cycle the model goes
into a brand-new World instead, every tenth also renders through the one-call API (its own renderer,
closed). After each cycle, at the same point (model unloaded, one frame drawn), the process's RSS and
wgpu's live-object counts and resource bytes are sampled. The run passes when, after a warm-up (the
first 30 % of cycles), the last samples are within ``--tolerance`` (5 %) of the first ones.

``--helmet`` loads the bundled DamagedHelmet (2048^2 textures) every tenth cycle as well (slower).
"""

from __future__ import annotations

import argparse
import base64
import io
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)


def rss_bytes() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    return 0


def gpu_objects() -> tuple:
    import wgpu

    d = wgpu.diagnostics.object_counts.get_dict()
    return int(d["total"]["count"]), int(d["total"]["resource_mem"])


def write_textured_gltf(folder: Path, seed: int) -> Path:
    """A quad with a 64x64 base colour and normal map (PNG data URIs), written as a .gltf file."""
    import numpy as np
    from PIL import Image

    rng = np.random.default_rng(seed)

    def png(a):
        buf = io.BytesIO()
        Image.fromarray(a).save(buf, format="PNG")
        return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()

    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)
    nrm = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    idx = np.array([0, 1, 2, 0, 2, 3], np.uint16)
    blob = pos.tobytes() + nrm.tobytes() + uv.tobytes() + idx.tobytes()
    views = [(0, 48), (48, 48), (96, 32), (128, 12)]
    doc = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "images": [{"uri": png(rng.integers(0, 255, (64, 64, 3), dtype=np.uint8))},
                   {"uri": png(np.full((64, 64, 3), (128, 128, 255), np.uint8))}],
        "textures": [{"source": 0}, {"source": 1}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0},
                       "normalTexture": {"index": 1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3,
                                    "material": 0}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    path = folder / f"quad{seed}.gltf"
    path.write_text(json.dumps(doc))
    return path


def run(frames: int, loads: int, size=(32, 32), helmet: bool = False, tolerance: float = 0.05, say=print,
        lighting: str = "auto") -> dict:
    import numpy as np

    from benzin.render.api import render_to_array
    from benzin.render.api.default_scene import asset_path, floor_model
    from benzin.render.renderer import Renderer
    from benzin.scene import Environment, ModelInstance, PerspectiveCamera, PointLight, Transform, World, load_model

    folder = Path(tempfile.mkdtemp(prefix="benzin-soak-"))
    files = [write_textured_gltf(folder, s) for s in range(4)]
    cam = PerspectiveCamera(yfov=0.9, aspect=size[0] / size[1])
    cam.look_at((0.0, 1.0, 4.0), (0.0, 0.0, 0.0))

    def base_world():
        w = World()
        w.create_entity(Transform(), ModelInstance(floor_model(6.0)))
        w.create_entity(Transform(translation=np.array([1.0, 2.0, 2.0])), PointLight((1.0, 0.9, 0.8), 8.0))
        w.create_entity(Environment(asset_path("venice_sunset_1k.hdr")))
        return w

    from benzin.render.settings import RenderSettings

    renderer = Renderer(None, size, RenderSettings(lighting=lighting), timers=True)
    world = base_world()
    per_cycle = max(1, frames // max(loads, 1))
    samples, drawn, t0 = [], 0, time.perf_counter()
    for cycle in range(loads):
        path = asset_path("DamagedHelmet.glb") if helmet and cycle % 10 == 5 else files[cycle % len(files)]
        model = load_model(path)
        target = base_world() if cycle % 4 == 3 else world  # a brand-new World now and then
        e = target.create_entity(Transform(translation=np.array([0.0, 0.5, 0.0])), ModelInstance(model))
        for _ in range(per_cycle - 1):
            renderer.render(target, cam).read() if drawn % 50 == 0 else renderer.render(target, cam)
            drawn += 1
        target.delete_entity(e, immediate=True)
        del model
        if cycle % 10 == 9:
            render_to_array(base_world(), cam, size=size)  # the one-call API: its own renderer, closed
        renderer.render(world, cam).read()  # the sampling point: model unloaded, a frame drawn and finished
        drawn += 1
        count, mem = gpu_objects()
        samples.append({"cycle": cycle, "frames": drawn, "rss": rss_bytes(), "gpu_objects": count, "gpu_bytes": mem})
        if say and (cycle % max(1, loads // 10) == 0 or cycle == loads - 1):
            s = samples[-1]
            say(f"cycle {cycle:4d}  frames {drawn:5d}  RSS {s['rss'] / 2**20:7.1f} MiB  GPU objects {count:4d}  "
                f"GPU bytes {mem / 2**20:6.1f} MiB  {time.perf_counter() - t0:6.1f} s")
    renderer.close()
    return {"frames": drawn, "loads": loads, "seconds": time.perf_counter() - t0, "samples": samples,
            **flatness(samples, tolerance)}


def flatness(samples: list, tolerance: float) -> dict:
    """Growth of each series from just after the warm-up to the end (mean of the last fifth over the
    mean of the fifth after the first 30 %); ``ok`` when every growth is within ``tolerance``."""
    n = len(samples)
    start = int(n * 0.3)
    width = max(1, n // 5)
    out, ok = {}, True
    for key in ("rss", "gpu_objects", "gpu_bytes"):
        first = sum(s[key] for s in samples[start:start + width]) / width
        last = sum(s[key] for s in samples[-width:]) / width
        growth = (last - first) / first if first else 0.0
        out[f"{key}_growth"] = growth
        ok &= growth <= tolerance
    out["ok"] = ok
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--frames", type=int, default=3000)
    p.add_argument("--loads", type=int, default=300)
    p.add_argument("--size", default="32x32")
    p.add_argument("--helmet", action="store_true", help="also load DamagedHelmet every tenth cycle")
    p.add_argument("--tolerance", type=float, default=0.05)
    p.add_argument("--lighting", default="auto",
                   help="auto, compute or fragment (compute tonemaps in compute where the adapter's default says: "
                        "GPUs; llvmpipe tonemaps in a fragment pass)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object (last line)")
    args = p.parse_args(argv)
    w, h = (int(x) for x in args.size.lower().split("x"))
    res = run(args.frames, args.loads, (w, h), args.helmet, args.tolerance, say=None if args.json else print,
              lighting=args.lighting)
    if args.json:
        print(json.dumps(res))
    else:
        print(f"{res['frames']} frames, {res['loads']} loads in {res['seconds']:.0f} s; growth after warm-up: "
              f"RSS {res['rss_growth']:+.1%}, GPU objects {res['gpu_objects_growth']:+.1%}, "
              f"GPU bytes {res['gpu_bytes_growth']:+.1%}"
              f" -> {'flat' if res['ok'] else 'NOT FLAT'} (tolerance {args.tolerance:.0%})")
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
