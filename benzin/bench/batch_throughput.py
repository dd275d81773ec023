"""Batch throughput: frames/s end to end (files on disk) for a dataset job, benzin vs pygfx vs pyrender.

The job (the issue's): 20 models x 50 random views at 512x512 under the bundled sky. Models: the
bundled DamagedHelmet + 19 procedural glTF files written here (boxes, spheres, tori, cylinders,
capsules, cones: 1k-20k triangles each, own PBR colours), or ``--model-dir DIR``.

Rows (``--rows``): benzin (``benzin batch``, files fsync'd) with colour + HDR EXR, colour only, or
colour + depth + instance; and the loops a user of a peer writes, each in a subprocess on the same
files and cameras (``--peer``): pygfx 0.17 colour only (``batch_pygfx.py``: ``canvas.draw()``, PNG)
and pyrender 0.1.45 colour + depth + instance (``batch_pyrender.py``: ``OffscreenRenderer.render``
plus its segmentation pass, PNG / NPY / PNG16; skipped with its reason where pyrender or its GL
platform is missing). A peer brings in the benzin row with its outputs. Each row reports
``frames_per_s`` over the whole run (model loading and first-frame pipeline compilation included)
and ``steady_frames_per_s`` after the first model (what a long job converges to); ``--repeat N``
runs every row N times, interleaved, and reports the median run and the range. Datasets go to a
temporary folder and are deleted (``--keep`` keeps them); results.json and results.md go to ``--out``.

    python benchmarks/batch_throughput.py --out DIR [--models 20 --views 50 --size 512]
        [--rows benzin-color] [--peer pygfx,pyrender|none] [--peer-budget S] [--repeat N]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import statistics
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ROWS = {"benzin-color-hdr": {"color": "png", "hdr": "exr"}, "benzin-color": {"color": "png"},  # label -> outputs
        "benzin-color-depth-instance": {"color": "png", "depth": "npy", "instance": "png16"}}


def make_models(folder: Path, count: int) -> list:
    """DamagedHelmet + procedural .glb files (deterministic), ``count`` in all."""
    import numpy as np
    import trimesh
    from trimesh.visual import TextureVisuals
    from trimesh.visual.material import PBRMaterial

    from ..render.api.default_scene import asset_path

    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / "00_helmet.glb"]
    shutil.copy(asset_path("DamagedHelmet.glb"), paths[0])
    makers = [lambda: trimesh.creation.icosphere(4, 0.5), lambda: trimesh.creation.torus(0.5, 0.18, 96, 48),
              lambda: trimesh.creation.box((1.0, 0.5, 0.7)), lambda: trimesh.creation.cylinder(0.4, 1.0, sections=128),
              lambda: trimesh.creation.capsule(0.8, 0.3, count=[48, 48]), lambda: trimesh.creation.cone(0.5, 1.0, 128)]
    rng = np.random.default_rng(18)
    for i in range(1, count):
        mesh = makers[i % len(makers)]()
        mesh.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
        mesh.apply_scale(rng.uniform(0.6, 1.6, 3))
        color = [int(c) for c in rng.integers(40, 255, 3)] + [255]
        material = PBRMaterial(baseColorFactor=color, metallicFactor=float(rng.random() > 0.5),
                               roughnessFactor=float(rng.uniform(0.2, 0.9)))
        mesh.visual = TextureVisuals(material=material)
        paths.append(folder / f"{i:02d}_{type(mesh).__name__.lower()}{i}.glb")
        mesh.export(paths[-1])
    return paths[:count]


class _Watch(threading.Thread):
    """Samples the manifest's frame count over time (for the steady-state rate)."""

    def __init__(self, manifest: Path):
        super().__init__(daemon=True)
        self.manifest, self.samples, self.done = manifest, [], threading.Event()

    def run(self):
        while not self.done.wait(0.02):
            try:
                n = self.manifest.read_bytes().count(b'"kind": "frame"')
            except OSError:
                n = 0
            self.samples.append((time.perf_counter(), n))


def steady_rate(samples, t_end, total, views) -> float | None:
    """Frames/s from the moment the first model's frames were all on disk to the end."""
    first = next(((t, n) for t, n in samples if n >= views), None)
    if first is None or total <= first[1] or t_end <= first[0]:
        return None
    return (total - first[1]) / (t_end - first[0])


def run_benzin(models, views: int, size: int, outputs: dict, work: Path, label: str, fsync: bool = True) -> dict:
    """``benzin batch`` on the job in a fresh process (cold: device, pipelines and caches are its own)."""
    job = {"name": label, "models": [str(p) for p in models], "output": str(work / label), "size": size,
           "cameras": {"type": "random", "count": views, "seed": 1, "distance": [1.0, 1.4]}, "outputs": outputs,
           "fsync": fsync}
    (work / f"{label}.json").write_text(json.dumps(job))
    shutil.rmtree(work / label, ignore_errors=True)  # a repeat starts from an empty folder
    watch = _Watch(work / label / "manifest.jsonl")
    watch.start()
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "benzin.cli", "batch", str(work / f"{label}.json"), "--json",
                           "--no-progress"], capture_output=True, text=True, cwd=str(REPO), env=_env())
    t1 = time.perf_counter()
    watch.done.set()
    watch.join()
    try:
        res = json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {"renderer": "benzin", "label": label, "error": f"exit {proc.returncode}: {proc.stderr.strip()[-400:]}"}
    files = [p for p in (work / label).rglob("*") if p.is_file()]
    return {"renderer": "benzin", "label": label, "outputs": list(outputs), "status": res["status"],
            "frames": res["frames_rendered"], "seconds": round(t1 - t0, 3),
            "frames_per_s": round(res["frames_rendered"] / (t1 - t0), 2),
            "steady_frames_per_s": _round(steady_rate(watch.samples, t1, res["frames_rendered"], views)),
            "bytes": sum(p.stat().st_size for p in files), "failed": res["failed"]}


def _env() -> dict:
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]))


def _round(x):
    return None if x is None else round(x, 2)


PEERS = {"pygfx": ("benzin.bench.batch_pygfx", "benzin-color"),  # peer -> (its loop, the benzin row it matches)
         "pyrender": ("benzin.bench.batch_pyrender", "benzin-color-depth-instance")}


def peer_config(models, views: int, size: int, work: Path, budget_s: float) -> Path:
    """The job as the peers' loops read it: the same files and cameras benzin renders, and the sky."""
    from ..batch.cameras import make_cameras
    from ..batch.job import CameraSpec
    from ..render.api.default_scene import asset_path
    from ..scene import load_model

    spec = CameraSpec(type="random", count=views, seed=1, distance=(1.0, 1.4))
    jobs = []
    for p in models:  # the same views benzin renders (the generator is seeded per model key)
        cams = make_cameras(spec, Path(p).stem, load_model(p), (size, size))
        views_ = [{"eye": c.position.tolist(), "target": (c.position + c.forward).tolist(),
                   "world_from_camera": c.world_from_view.tolist(),
                   "yfov_deg": math.degrees(c.yfov), "znear": c.znear} for c, _ in cams]
        jobs.append({"path": str(p), "cameras": views_})
    cfg = {"size": size, "models": jobs, "hdr": str(asset_path("venice_sunset_1k.hdr")), "budget_s": budget_s,
           "outputs": list(ROWS["benzin-color-depth-instance"])}
    path = work / "peers.json"
    path.write_text(json.dumps(cfg))
    return path


def run_peer(peer: str, config: Path, work: Path, label: str) -> dict:
    """One peer loop in a fresh process; ``skipped`` (with pyrender's reason) when it cannot run here."""
    module, _ = PEERS[peer]
    if peer == "pyrender" and importlib.util.find_spec("pyrender") is None:
        return {"renderer": peer, "label": label, "skipped": "pyrender not installed (pip install 'benzin[compare]')"}
    cfg = dict(json.loads(config.read_text()), out=str(work / label))
    shutil.rmtree(work / label, ignore_errors=True)
    (work / f"{label}.json").write_text(json.dumps(cfg))
    env = _env()
    if peer == "pyrender":
        env.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        proc = subprocess.run([sys.executable, "-m", module, str(work / f"{label}.json")], capture_output=True,
                              text=True, timeout=cfg["budget_s"] * 3 + 120, env=env, cwd=str(REPO))
    except subprocess.TimeoutExpired:
        return {"renderer": peer, "label": label, "error": "timeout"}
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith("BENCH_JSON "):
            res = {"renderer": peer, "label": label, "outputs": ["color"], **json.loads(line[11:])}
            res.pop("traceback", None)
            return res
    tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
    return {"renderer": peer, "label": label, "error": f"exit {proc.returncode}: {' | '.join(tail)[:400]}"}


def aggregate(runs: list) -> dict:
    """One row from repeated runs: the median run's numbers, frames/s of every run and their range."""
    ok = [r for r in runs if not r.get("error") and not r.get("skipped")]
    if not ok:
        return runs[0]
    row = dict(sorted(ok, key=lambda r: r["frames_per_s"])[len(ok) // 2])
    fps = [r["frames_per_s"] for r in ok]
    row.update(frames_per_s=round(statistics.median(fps), 2), runs=fps, spread=[min(fps), max(fps)],
               failed_runs=len(runs) - len(ok))
    steady = [r["steady_frames_per_s"] for r in ok if r.get("steady_frames_per_s")]
    row["steady_frames_per_s"] = round(statistics.median(steady), 2) if steady else None
    return row


def ratios(rows: list) -> dict:
    """benzin / peer frames/s (end to end and steady) for each peer against the benzin row with its outputs."""
    by = {r["label"]: r for r in rows if not r.get("error") and not r.get("skipped")}
    out = {}
    for peer, (_, match) in PEERS.items():
        if peer in by and match in by:
            b, g = by[match], by[peer]
            out[peer] = {"benzin_row": match, "end_to_end": round(b["frames_per_s"] / g["frames_per_s"], 2),
                         "steady": _round(b["steady_frames_per_s"] / g["steady_frames_per_s"]
                                          if b["steady_frames_per_s"] and g.get("steady_frames_per_s") else None)}
    return out


def markdown(res: dict) -> str:
    m = res["meta"]
    lines = [f"# Batch throughput: {m['models']} models x {m['views']} views at {m['size']}x{m['size']}",
             "", f"Adapter: {m['adapter']}; {m['cpus']} CPU cores; load average {m['load_before']} before, "
                 f"{m['load_after']} after; {m['repeat']} run(s) per row, interleaved; frames/s end to end "
                 "(files on disk), the median run, the range over the runs.", "",
             "| renderer | outputs | frames | seconds | frames/s | range | steady frames/s | MB written |",
             "|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        if r.get("error") or r.get("skipped"):
            why = f"error: {r['error']}" if r.get("error") else f"skipped: {r['skipped']}"
            lines.append(f"| {r['renderer']} | | | | {why} | | | |")
            continue
        spread = r.get("spread") or [r["frames_per_s"]] * 2
        lines.append(f"| {r['renderer']} | {'+'.join(r['outputs'])} | {r['frames']} | {r['seconds']} | "
                     f"{r['frames_per_s']} | {spread[0]}-{spread[1]} | {r.get('steady_frames_per_s')} | "
                     f"{r.get('bytes', 0) / 1e6:.1f} |")
    for r in res["rows"]:
        if r.get("gl_renderer"):
            lines += ["", f"pyrender {r['pyrender']}, PyOpenGL {r['pyopengl']}, {r['platform']}: {r['gl_renderer']}"]
    for peer, q in res.get("ratios", {}).items():
        lines += ["", f"benzin / {peer} ({'+'.join(ROWS[q['benzin_row']])}), end to end: **{q['end_to_end']}x** "
                      f"(steady: {q['steady']}x)"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--models", type=int, default=20)
    p.add_argument("--quiet", action="store_true", help="print nothing (results.json, results.md only)")
    p.add_argument("--views", type=int, default=50)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--model-dir", default=None, help="use these model files instead of the generated ones")
    p.add_argument("--peer", default="pygfx,pyrender", help=f"peer loops, from {', '.join(PEERS)}, or none")
    p.add_argument("--pygfx-budget", "--peer-budget", dest="peer_budget", type=float, default=20.0,
                   help="seconds of peer frames at most per run (a peer stops early)")
    p.add_argument("--repeat", type=int, default=1, help="runs per row, interleaved (median and range)")
    p.add_argument("--out", default="bench-batch")
    p.add_argument("--keep", action="store_true", help="keep the rendered datasets (in --out/datasets)")
    p.add_argument("--rows", default="benzin-color-hdr,benzin-color",
                   help=f"benzin rows, from {', '.join(ROWS)} (a peer adds the row it is compared with)")
    p.add_argument("--no-fsync", action="store_true", help="benzin rows without fsync per file (the job's 'fsync')")
    args = p.parse_args(argv)
    peers = [q for q in args.peer.split(",") if q and q != "none"]
    labels = [r for r in args.rows.split(",") if r]
    if unknown := [q for q in peers if q not in PEERS] + [r for r in labels if r not in ROWS]:
        p.error(f"unknown row or peer: {', '.join(unknown)}")
    labels += [PEERS[q][1] for q in peers if PEERS[q][1] not in labels]
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    work = out / "datasets" if args.keep else Path(tempfile.mkdtemp(prefix="benzin-batch-bench-"))
    work.mkdir(parents=True, exist_ok=True)
    try:
        if args.model_dir:
            from ..batch.models import MODEL_EXTENSIONS

            found = sorted(q for q in Path(args.model_dir).rglob("*") if q.suffix.lower() in MODEL_EXTENSIONS)
            models = found[:args.models]
        else:
            models = make_models(work / "models", args.models)
        sync, load_before = not args.no_fsync, _load()
        config = peer_config(models, args.views, args.size, work, args.peer_budget) if peers else None
        runs = {label: [] for label in labels + peers}
        for _ in range(max(1, args.repeat)):  # interleaved: a change in the machine's load hits every row alike
            for label in labels:
                runs[label].append(run_benzin(models, args.views, args.size, ROWS[label], work, label, sync))
            for q in peers:
                runs[q].append(run_peer(q, config, work, q))
        rows = [aggregate(r) for r in runs.values()]
        from ..gpu.backend import adapter_summary, choose_adapter

        a = adapter_summary(choose_adapter())
        res = {"meta": {"models": len(models), "views": args.views, "size": args.size, "cpus": os.cpu_count(),
                        "fsync": sync, "repeat": max(1, args.repeat), "load_before": load_before,
                        "load_after": _load(), "adapter": f"{a['name']} ({a['backend']}, {a['driver']})",
                        "started": time.strftime("%Y-%m-%d %H:%M:%S")}, "rows": rows, "ratios": ratios(rows)}
        (out / "results.json").write_text(json.dumps(res, indent=1))
        (out / "results.md").write_text(markdown(res))
        if not args.quiet:
            print(markdown(res))
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    return 0


def _load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg())


if __name__ == "__main__":
    sys.exit(main())
