"""``benzin bench --scene envbuild``: the environment build's time and its prefilter's error, by sample count.

Time: ``EnvironmentMaps.build`` of the venice 1k map (already decoded: ``prepare_equirect`` is CPU work,
timed once apart) plus the wait for its last specular mip (a read-back of it), warm pipelines, median
and p5..p95 of ``ENV_RUNS`` builds per setting. Error: every specular mip against the float64
quadrature of the split-sum GGX lobe (``env_reference.prefilter_errors``) at cube 64, where the
reference costs about a second.
"""

from __future__ import annotations

import time

import numpy as np

from .runner import new_device, say
from .scenes import hdr_path, resolve_assets

ENV_RUNS = 7
TIMED = ((256, (16, 32, 64)), (512, (32,)))  # (cube size, prefilter_samples values) timed
ACCURACY_SAMPLES = (16, 32, 64, 4096)  # at cube 64


def _pct(values, q):
    return round(float(np.percentile(values, q)), 2)


def run_envbuild(opts, timed=TIMED, accuracy=ACCURACY_SAMPLES, runs=ENV_RUNS, accuracy_cube=64) -> dict:
    from ..render.environment import EnvironmentMaps
    from ..render.environment.prepare import prepare_equirect
    from ..render.environment.readback import read_cube
    from .env_reference import prefilter_errors

    device = new_device()
    t0 = time.perf_counter()
    prepared = prepare_equirect(hdr_path(resolve_assets(opts.assets)))
    out = {"prepare_s": round(time.perf_counter() - t0, 3), "build": [], "accuracy": []}
    for cube, samples in timed:
        for n in samples:
            walls = []
            for i in range(runs + 1):  # the first warms the pipelines
                env = EnvironmentMaps(device, prepared, cube_size=cube, prefilter_samples=n)
                t0 = time.perf_counter()
                env.build()
                read_cube(device, env.specular, env.specular_mips - 1)
                walls.append((time.perf_counter() - t0) * 1000)
                env.destroy()
            w = walls[1:]
            row = {"cube_size": cube, "prefilter_samples": n, "build_ms_median": _pct(w, 50),
                   "build_ms_p5": _pct(w, 5), "build_ms_p95": _pct(w, 95), "runs": len(w)}
            say(opts, f"  env build cube {cube}, {n} samples: {row['build_ms_median']} ms "
                      f"(p5 {row['build_ms_p5']}, p95 {row['build_ms_p95']})")
            out["build"].append(row)
    for n in accuracy:
        env = EnvironmentMaps(device, prepared, cube_size=accuracy_cube, prefilter_samples=n).build()
        rms, worst = prefilter_errors(device, env)
        env.destroy()
        out["accuracy"].append({"cube_size": accuracy_cube, "prefilter_samples": n,
                                "rms_over_mean": [round(x, 4) for x in rms],
                                "worst_over_peak": [round(x, 4) for x in worst]})
        say(opts, f"  prefilter {n} samples vs float64, mips 1..: RMS {np.round(rms, 3)} worst {np.round(worst, 3)}")
    return out


def envbuild_markdown(res) -> list:
    lines = ["", f"## Environment build (prepare_equirect {res['prepare_s']} s, CPU)", "",
             "| cube | prefilter_samples | build + wait ms median | p5 | p95 | runs |", "|---|---|---|---|---|---|"]
    lines += [f"| {r['cube_size']} | {r['prefilter_samples']} | {r['build_ms_median']} | {r['build_ms_p5']} | "
              f"{r['build_ms_p95']} | {r['runs']} |" for r in res["build"]]
    lines += ["", "Prefilter error against the float64 quadrature, specular mips 1..:", "",
              "| cube | prefilter_samples | RMS / mean | worst / peak |", "|---|---|---|---|"]
    lines += [f"| {r['cube_size']} | {r['prefilter_samples']} | {', '.join(f'{x:.3f}' for x in r['rms_over_mean'])} | "
              f"{', '.join(f'{x:.3f}' for x in r['worst_over_peak'])} |" for r in res["accuracy"]]
    return lines
