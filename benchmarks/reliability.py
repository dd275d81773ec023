"""benzin benchmark: the figures behind docs/reliability.md (memory and time on hostile-sized inputs).

Usage: python benchmarks/reliability.py [--only api,nodes,chain,hdri] [--calls 8] [--hdri-sizes 8192,16384] [--out FILE]

Each figure is measured in a child process of its own, so peak RSS (``ru_maxrss``) belongs to it alone:

- ``api``: RSS after each of N ``render_to_png(DamagedHelmet, 64x64)`` calls in one process, and the
  growth per call (least-squares slope after the first call; the one-call API used to leak 118-245 MB a call);
- ``nodes``: loading a glTF with 100,000 nodes (``load_model`` wall time, median of 3);
- ``chain``: the transform system's first update of a 100,000-deep parent chain created children first;
- ``hdri``: preparing 8k x 4k and 16k x 8k Radiance environments (the CPU part of the environment build:
  decode, SH projection, downsampling, the float16 upload copy): peak RSS and time. The files are
  generated once into the system temp folder (about 0.7 GB for both; 8k alone needs > 7 GB before).

Prints one JSON object (also written to ``--out``).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from _common import ROOT

CHILD = {
    "api": """
import json, sys, time
from benzin.render.api import render_to_png
from benzin.render.api.default_scene import asset_path
def rss():
    return next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmRSS")) / 1024
out, times = [], []
for i in range({calls}):
    t = time.perf_counter(); render_to_png(asset_path("DamagedHelmet.glb"), "{tmp}/api.png", size=(64, 64))
    times.append(time.perf_counter() - t); out.append(rss())
import numpy as np
slope = float(np.polyfit(np.arange(1, len(out)), out[1:], 1)[0]) if len(out) > 2 else 0.0  # after the warm-up call
print(json.dumps({{"rss_mb": out, "mb_per_call": slope, "seconds_per_call": times}}))
""",
    "nodes": """
import json, statistics, time, base64
import numpy as np
from benzin.scene import load_model
n = 100_000
pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
uri = "data:application/octet-stream;base64," + base64.b64encode(pos).decode()
doc = {{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": 36, "uri": uri}}],
       "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
       "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}}],
       "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
       "nodes": [{{"mesh": 0, "translation": [i * 0.01, 0, 0]}} for i in range(n)],
       "scenes": [{{"nodes": list(range(n))}}], "scene": 0}}
open("{tmp}/nodes.gltf", "w").write(json.dumps(doc))
times = []
for _ in range(3):
    t = time.perf_counter(); m = load_model("{tmp}/nodes.gltf"); times.append(time.perf_counter() - t)
t = time.perf_counter(); m.bounds(); b = time.perf_counter() - t
print(json.dumps({{"nodes": n, "load_s": statistics.median(times), "load_s_all": times, "bounds_s": b}}))
""",
    "chain": """
import json, time
from benzin.scene import Transform, World, transforms
n = 100_000
w = World()
ents = [w.create_entity() for _ in range(n)]
t = time.perf_counter()
for i, e in enumerate(ents):
    w.add_component(e, Transform(translation=(0.001, 0, 0), parent=ents[i + 1] if i + 1 < n else None))
create = time.perf_counter() - t
t = time.perf_counter(); ts = transforms.update(w); update = time.perf_counter() - t
x = float(ts.world_matrix(ents[0])[0, 3])
print(json.dumps({{"depth": n, "create_s": create, "first_update_s": update, "x_of_deepest": x}}))
""",
    "hdri": """
import json, resource, time
import numpy as np
from benzin.render.environment.prepare import prepare_equirect
t = time.perf_counter()
e = prepare_equirect("{path}")
rgba = np.empty(e.image.shape[:2] + (4,), np.float16); rgba[..., :3] = np.minimum(e.image, 65000); rgba[..., 3] = 1
print(json.dumps({{"source": list(e.source_shape), "kept": list(e.image.shape), "seconds": time.perf_counter() - t,
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
""",
}


def write_hdr(path: Path, width: int):
    """A 2:1 RGBE file with RLE scanlines (a gradient plus noise), written strip by strip."""
    import numpy as np

    from benzin.render.environment.hdr import float_to_rgbe

    h = width // 2
    rng = np.random.default_rng(0)
    with open(path, "wb") as out:
        out.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {width}\n".encode())
        for y0 in range(0, h, 256):
            rows = min(256, h - y0)
            ramp = np.linspace(0, 4, width, dtype=np.float32)[None, :, None]
            v = ramp + rng.random((rows, width, 3), dtype=np.float32)
            px = float_to_rgbe(v)
            for r in range(rows):
                out.write(bytes([2, 2, width >> 8, width & 255]))
                for c in range(4):
                    ch = px[r, :, c]
                    runs = (ch[x:x + 128] for x in range(0, width, 128))
                    out.write(b"".join(bytes([len(r)]) + r.tobytes() for r in runs))


def child(code: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=3600)
    if proc.returncode:
        return {"error": proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else f"exit {proc.returncode}"}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", default="api,nodes,chain,hdri")
    p.add_argument("--calls", type=int, default=8)
    p.add_argument("--hdri-sizes", default="8192,16384")
    p.add_argument("--out", default=None)
    args = p.parse_args()
    tmp = Path(tempfile.gettempdir()) / "benzin-reliability"
    tmp.mkdir(exist_ok=True)
    res = {}
    for what in args.only.split(","):
        if what == "hdri":
            res["hdri"] = {}
            for w in (int(x) for x in args.hdri_sizes.split(",")):
                path = tmp / f"env{w}.hdr"
                if not path.exists():
                    write_hdr(path, w)
                res["hdri"][f"{w}x{w // 2}"] = child(CHILD["hdri"].format(path=path))
        else:
            res[what] = child(CHILD[what].format(tmp=tmp, calls=args.calls))
        print(f"{what}: {json.dumps(res[what])}", file=sys.stderr)
    text = json.dumps(res, indent=2)
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
