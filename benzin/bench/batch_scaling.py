"""Batch scaling: one dataset job split over K renderer processes, frames/s end to end against one process.

Issue #20's measurement. The job is the throughput benchmark's (``batch_throughput.make_models``: 20
models x 50 random views at 512x512, colour PNG + HDR EXR by default), sharded by model round-robin
into K sub-jobs, each rendered by its own ``benzin batch`` process started at the same moment, so the
K devices work concurrently exactly as K Ray actors do (one device and one renderer per worker). Rows:

- ``procs``: K processes with ``BENZIN_ADAPTER`` from ``--adapters`` (``#0,#1`` = one per GPU of a
  multi-GPU host; ``#0,#0`` = two workers sharing one GPU; on a CPU-only machine lavapipe devices);
- ``ray``: the same job through ``benzin batch --ray`` with ``cluster.workers = K`` on a local Ray
  cluster (only where the ``[cluster]`` extra is installed; ``--no-ray`` skips it).

Each row gives frames, wall seconds from the first start to the last exit, frames/s, frames/s per
worker and the scaling efficiency against the K = 1 row of the same kind. Scaling stops where a shared
resource saturates: on one GPU the GPU itself (or its raster units), on a CPU the cores (lavapipe
renders with all of them), everywhere the encoder threads and the disk; results.md says which by the
per-worker rate.

    python benchmarks/batch_scaling.py --out DIR [--workers 1,2] [--adapters '#0,#0'] [--models 20 --views 50]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from .batch_throughput import REPO, ROWS, _env, make_models


def _job(name: str, models, views: int, size: int, outputs: dict, out: Path, workers: int | None = None,
         gpus: float | None = None) -> dict:
    job = {"name": name, "models": [str(p) for p in models], "output": str(out), "size": size,
           "cameras": {"type": "random", "count": views, "seed": 1, "distance": [1.0, 1.4]}, "outputs": outputs}
    if workers:
        job["cluster"] = {"workers": workers, "num_cpus": 1}  # a CPU-only cluster: one lavapipe device each
        if gpus:
            job["cluster"]["num_gpus"] = gpus  # e.g. 0.5: two actors sharing one GPU
    return job


def _frames(folder: Path) -> int:
    """Finished frames in every manifest under ``folder`` (the files on disk are what counts)."""
    return sum(m.read_bytes().count(b'"kind": "frame"') for m in folder.rglob("manifest.jsonl"))


def run_processes(models, k: int, adapters: list[str], views: int, size: int, outputs: dict, work: Path) -> dict:
    """K concurrent ``benzin batch`` processes, model i going to process i % K."""
    root = work / f"procs{k}"
    procs, t0 = [], time.perf_counter()
    for i in range(k):
        shard = models[i::k]
        path = root / f"shard{i}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(_job(f"shard{i}", shard, views, size, outputs, root / f"out{i}")))
        env = dict(_env(), BENZIN_ADAPTER=adapters[i % len(adapters)]) if adapters else _env()
        procs.append(subprocess.Popen([sys.executable, "-m", "benzin.cli", "batch", str(path), "--json",
                                       "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      text=True, cwd=str(REPO), env=env))
    errors = []
    for p in procs:
        out, err = p.communicate()
        try:
            json.loads(out)
        except json.JSONDecodeError:
            errors.append(f"exit {p.returncode}: {err.strip()[-300:]}")
    seconds = time.perf_counter() - t0
    row = {"kind": "procs", "workers": k, "adapters": adapters[:k] if adapters else None,
           "frames": _frames(root), "seconds": round(seconds, 3)}
    if errors:
        row["error"] = " | ".join(errors)
    return row


def run_ray(models, k: int, views: int, size: int, outputs: dict, work: Path, gpus: float | None = None) -> dict:
    """The job through ``benzin batch --ray`` with K workers on a local cluster (Ray's own start-up included)."""
    root = work / f"ray{k}"
    root.mkdir(parents=True, exist_ok=True)
    path = root / "job.json"
    path.write_text(json.dumps(_job(f"ray{k}", models, views, size, outputs, root / "out", workers=k, gpus=gpus)))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "benzin.cli", "batch", str(path), "--ray", "--json", "--no-progress"],
                          capture_output=True, text=True, cwd=str(REPO), env=_env())
    row = {"kind": "ray", "workers": k, "frames": _frames(root), "seconds": round(time.perf_counter() - t0, 3)}
    if proc.returncode != 0:
        row["error"] = f"exit {proc.returncode}: {proc.stderr.strip()[-300:]}"
    return row


def finish(rows: list[dict]) -> list[dict]:
    """frames/s, per worker, and the efficiency against the same kind's one-worker row."""
    for r in rows:
        r["frames_per_s"] = round(r["frames"] / r["seconds"], 2) if r["seconds"] > 0 else None
        r["per_worker"] = round(r["frames_per_s"] / r["workers"], 2) if r["frames_per_s"] else None
    for r in rows:
        one = next((q for q in rows if q["kind"] == r["kind"] and q["workers"] == 1 and q["frames_per_s"]), None)
        r["efficiency"] = round(r["frames_per_s"] / (one["frames_per_s"] * r["workers"]), 3) \
            if one and r["frames_per_s"] else None
    return rows


def markdown(res: dict) -> str:
    m = res["meta"]
    lines = [f"# Batch scaling: {m['models']} models x {m['views']} views at {m['size']}x{m['size']}, "
             f"outputs {'+'.join(m['outputs'])}", "",
             f"Host: {m['cpus']} CPU cores; adapter(s): {m['adapter']}. Frames/s end to end (files on disk), "
             "wall time from the first worker's start to the last one's exit (cold starts included).", "",
             "| kind | workers | adapters | frames | seconds | frames/s | per worker | efficiency |",
             "|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        ad = ",".join(r.get("adapters") or []) or "-"
        err = f" error: {r['error'][:120]}" if r.get("error") else ""
        lines.append(f"| {r['kind']} | {r['workers']} | {ad} | {r['frames']} | {r['seconds']} | "
                     f"{r['frames_per_s']} | {r['per_worker']} | {r['efficiency']}{err} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--models", type=int, default=20)
    p.add_argument("--views", type=int, default=50)
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--adapters", default="", help="BENZIN_ADAPTER per process, comma-separated (cycled)")
    p.add_argument("--rows", default="benzin-color-hdr", choices=tuple(ROWS))
    p.add_argument("--no-ray", action="store_true", help="skip the Ray rows")
    p.add_argument("--ray-gpus", type=float, default=None, help="GPUs per Ray actor (default: none, CPU actors)")
    p.add_argument("--out", default="bench-batch-scaling")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    counts = [int(x) for x in args.workers.split(",")]
    adapters = [a for a in args.adapters.split(",") if a]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="benzin-batch-scaling-"))
    try:
        models = make_models(work / "models", args.models)
        outputs = ROWS[args.rows]
        rows = [run_processes(models, k, adapters, args.views, args.size, outputs, work) for k in counts]
        try:
            import ray  # noqa: F401
            have_ray = True
        except ImportError:
            have_ray = False
        if have_ray and not args.no_ray:
            rows += [run_ray(models, k, args.views, args.size, outputs, work, args.ray_gpus) for k in counts]
        from ..gpu.backend import adapter_summary, choose_adapter

        a = adapter_summary(choose_adapter())
        res = {"meta": {"models": len(models), "views": args.views, "size": args.size, "outputs": list(outputs),
                        "cpus": os.cpu_count(), "adapter": f"{a['name']} ({a['backend']})", "ray": have_ray,
                        "started": time.strftime("%Y-%m-%d %H:%M:%S")}, "rows": finish(rows)}
        (out / "results.json").write_text(json.dumps(res, indent=1))
        (out / "results.md").write_text(markdown(res))
        if not args.quiet:
            print(markdown(res))
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0
