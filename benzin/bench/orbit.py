"""``benzin bench --scene orbit`` (and ``orbit-default``): issue 21's orbit jobs, benzin and pygfx side by side.

Each run is a fresh process (``orbit_job.py``): import, device, DamagedHelmet, one sun + ambient (``orbit-default``:
the default scene, orbit_scenes.py), ``--frames`` views orbiting it, every frame read back whole into numpy. Engines
run interleaved (pygfx, benzin, pygfx, benzin, ...) ``--repeats`` times, so a load change on a shared machine hits
both alike; rows give the median and the spread (min..max) of frames/s and first frame, and benzin's GPU ms per pass
(timestamps; median over runs of each run's median). The adapter is the one ``BENZIN_BACKEND`` / ``BENZIN_ADAPTER``
pick; pygfx is pointed at the same backend.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from .orbit_scenes import DEFAULT_JOB_LIGHTS

REPO = Path(__file__).resolve().parents[2]
WGPU_BACKEND = {"gl": "OpenGL", "opengl": "OpenGL", "vulkan": "Vulkan", "metal": "Metal", "dx12": "D3D12"}
# (label, engine, job keys): benzin's defaults for the adapter in the pygfx loop and through render_many (frames in
# flight: orbit_job.py), and the compute geometry mode beside them
ENGINES = (("pygfx", "pygfx", {}), ("benzin", "benzin", {}),
           ("benzin render_many", "benzin", {"api": "render_many"}),
           ("benzin compute-geometry", "benzin", {"settings": {"geometry": "compute"}}))


def run_job(cfg: dict, timeout_s: float) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [x for x in env.get("PYTHONPATH", "").split(os.pathsep) if x])
    env.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    # Both engines start from compiled bytecode, as installed packages do (pip compiles pygfx's; a
    # PYTHONDONTWRITEBYTECODE shell left benzin's source recompiled in every run: +0.6 CPU s of first frame).
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    backend = (env.get("BENZIN_BACKEND") or "").lower()
    if backend in WGPU_BACKEND:
        env["WGPU_BACKEND_TYPE"] = WGPU_BACKEND[backend]
    try:
        proc = subprocess.run([sys.executable, "-m", "benzin.bench.orbit_job", json.dumps(cfg)], cwd=str(REPO),
                              env=env, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout_s:.0f} s"}
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith("BENCH_JSON "):
            return json.loads(line[len("BENCH_JSON "):])
    tail = (proc.stderr or proc.stdout or "").strip().splitlines()[-3:]
    return {"error": f"exited with code {proc.returncode}: {' | '.join(tail)[:400]}"}


def _spread(values) -> dict:
    v = np.asarray([x for x in values if x is not None], np.float64)
    if v.size == 0:
        return {"n": 0, "median": None, "min": None, "max": None}
    return {"n": int(v.size), "median": round(float(np.median(v)), 3), "min": round(float(v.min()), 3),
            "max": round(float(v.max()), 3)}


def summarize(label: str, runs: list) -> dict:
    ok = [r for r in runs if "error" not in r]
    row = {"label": label, "runs": runs, "fps": _spread(r["fps"] for r in ok),
           "first_frame_s": _spread(r["first_frame_s"] for r in ok),
           "cpu_ms_per_frame": _spread(r.get("cpu_ms_per_frame") for r in ok),
           "first_frame_cpu_s": _spread(r.get("first_frame_cpu_s") for r in ok)}
    passes = sorted({k for r in ok for k in r.get("gpu_pass_ms", {})})
    row["gpu_pass_ms"] = {k: _spread(r["gpu_pass_ms"].get(k) for r in ok) for k in passes}
    if not ok:
        row["error"] = runs[-1].get("error") if runs else "no runs"
    return row


def run_orbit(opts, engines=ENGINES, job: str = "helmet", lights: int | None = None) -> dict:
    """``job``: "helmet" (the orbit job) or "default" (the default scene with ``lights``, default 6:
    orbit_scenes.py)."""
    frames = max(2, min(int(opts.frames), 120))
    repeats = max(1, int(getattr(opts, "repeats", 3)))
    lights = DEFAULT_JOB_LIGHTS if lights is None else int(lights)
    scene = {"job": job, **({"lights": lights} if job == "default" else {})}
    runs = {label: [] for label, _, _ in engines}
    for rep in range(repeats):
        for label, engine, keys in engines:
            cfg = {"engine": engine, "size": list(opts.size), "frames": frames, "warmup": 2, **scene, **keys}
            res = run_job(cfg, timeout_s=max(120.0, opts.budget_s * 8))
            runs[label].append(res)
            if not opts.quiet:
                print(f"  orbit {label} run {rep + 1}/{repeats}: " +
                      (f"{res['fps']} frames/s, first frame {res['first_frame_s']} s, passes {res.get('gpu_pass_ms')}"
                       if "error" not in res else f"ERROR {res['error']}"), flush=True)
    rows = [summarize(label, runs[label]) for label, _, _ in engines]
    peer = next((r["fps"]["median"] for r in rows if r["label"] == "pygfx"), None)
    for r in rows:
        f = r["fps"]["median"]
        r["fps_over_pygfx"] = round(f / peer, 3) if f and peer else None
    adapter = next((x.get("adapter") for r in rows for x in r["runs"] if x.get("adapter")), None)
    backend = next((x.get("backend") for r in rows for x in r["runs"] if x.get("backend")), None)
    return {**scene, "size": list(opts.size), "frames": frames, "repeats": repeats, "adapter": adapter,
            "backend": backend,
            "load_avg": list(os.getloadavg()), "cpus": os.cpu_count(), "rows": rows}


def markdown(res: dict) -> list:
    w, h = res["size"]
    la = ", ".join(f"{x:.1f}" for x in res.get("load_avg", []))
    what = (f"the default scene, {res['lights']} lights" if res.get("job") == "default" else "DamagedHelmet")
    out = [f"## Orbit job (issue 21), {what}: {w}x{h}, {res['frames']} views read back per run, {res['repeats']} "
           f"interleaved runs, {res.get('adapter')} ({res.get('backend')}), load average {la} on "
           f"{res.get('cpus')} CPUs\n",
           "| engine | frames/s median (min..max) | x pygfx | CPU ms/frame, all threads | first frame s median "
           "(min..max) | first frame CPU s | GPU ms per pass |",
           "|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        if r.get("error"):
            err = " ".join(str(r["error"]).split()).replace("|", "/")  # one table cell: no newlines, no pipes
            out.append(f"| {r['label']} | error: {err[:80]} | | | | | |")
            continue
        f, s, c = r["fps"], r["first_frame_s"], r["cpu_ms_per_frame"]
        fc = r.get("first_frame_cpu_s") or {}
        passes = ", ".join(f"{k} {v['median']}" for k, v in r["gpu_pass_ms"].items() if v["median"] is not None)
        out.append(f"| {r['label']} | {f['median']} ({f['min']}..{f['max']}) | {r.get('fps_over_pygfx')} | "
                   f"{c['median']} ({c['min']}..{c['max']}) | "
                   f"{s['median']} ({s['min']}..{s['max']}) | {fc.get('median')} | {passes or '-'} |")
    return out + [""]
