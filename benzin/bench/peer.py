"""Peer side by side: pygfx (one subprocess per configuration) against benzin, same scene and machine.

Both sides are timed the same way: wall time of one frame's draw call + a 1-pixel read-back of the
output (``benzin.bench.sync.PixelSync``), median over frames after warm-up. benzin's GPU-timestamp
total is reported beside it. A configuration pygfx cannot render reports its error string.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from . import scenes as S
from .runner import run_config
from .timing import p

PEER_LIGHTS = (6, 110, 192)  # the brief's bar: 6 and 110 lights render in pygfx 0.17, 192 does not
REPO = Path(__file__).resolve().parents[2]


def run_pygfx(cfg: dict, timeout_s: float) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [x for x in env.get("PYTHONPATH", "").split(os.pathsep) if x])
    env.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    try:
        proc = subprocess.run([sys.executable, "-m", "benzin.bench.peer_pygfx", json.dumps(cfg)],
                              cwd=str(REPO), env=env,
                              capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout_s:.0f} s"}
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith("BENCH_JSON "):
            return json.loads(line[len("BENCH_JSON "):])
    tail = (proc.stderr or proc.stdout or "").strip().splitlines()[-3:]
    return {"error": f"pygfx process exited with code {proc.returncode}: {' | '.join(tail)[:500]}"}


def run_peer(opts, assets, light_runs=()) -> list:
    if opts.peer != "pygfx":
        return [{"error": f"unknown peer {opts.peer!r} (only 'pygfx')"}]
    helmet = S.find_model(assets, "DamagedHelmet")
    box = S.find_model(assets, "BoomBoxWithAxes")
    counts = list(opts.lights) if opts.lights else list(PEER_LIGHTS)
    rows = []
    for n in counts:
        cfg = {"size": list(opts.size), "lights": n, "frames": opts.frames, "warmup": opts.warmup,
               "sync_frames": opts.sync_frames, "budget_s": opts.budget_s, "helmet": str(helmet),
               "box": str(box) if box else None, "hdr": str(S.hdr_path(assets)),
               "intensity": S.THESIS_INTENSITY, "range": S.THESIS_RANGE}
        peer = run_pygfx(cfg, opts.peer_timeout_s)
        ours = run_config(opts, f"peer benzin A {n} lights", lambda n=n: S.scene_a(n, assets), {"lighting": "auto"})
        b_wall = p(ours, "wall_synced_ms", "median")
        g_wall = p(peer, "wall_synced_ms", "median")
        row = {"lights": n, "size": list(opts.size),
               "benzin_wall_synced_ms": b_wall, "benzin_wall_synced_p95_ms": p(ours, "wall_synced_ms", "p95"),
               "benzin_gpu_ms": p(ours, "gpu_total_ms", "median"), "benzin_cpu_ms": p(ours, "cpu_encode_ms", "median"),
               "benzin_lighting": ours.get("lighting"), "benzin_error": ours.get("error"),
               "pygfx_wall_synced_ms": g_wall, "pygfx_wall_synced_p95_ms": p(peer, "wall_synced_ms", "p95"),
               "pygfx_cpu_ms": p(peer, "cpu_ms", "median"), "pygfx_first_frame_s": peer.get("first_frame_s"),
               "benzin_first_frame_s": ours.get("first_frame_s"), "pygfx_error": peer.get("error"),
               "pygfx_notes": peer.get("notes"), "pygfx_version": peer.get("pygfx"),
               "ratio_pygfx_over_benzin": round(g_wall / b_wall, 3) if g_wall and b_wall else None}
        if peer.get("error_detail"):
            row["pygfx_error_detail"] = peer["error_detail"]
        if not opts.quiet:
            pg = f"{g_wall} ms" if g_wall is not None else f"cannot render ({peer.get('error')})"
            print(f"  pygfx {n} lights: {pg}; benzin {b_wall} ms", flush=True)
        rows.append(row)
    return rows
