"""The markdown tables of ``benzin bench --scene lights`` (results["lights"], see lights.py)."""

from __future__ import annotations

from .report import _table, f
from .timing import p

HEAD = ["config", "assign ms (count+fill)", "build ms (scan)", "shading ms", "lighting + culling ms", "frame GPU ms",
        "lights/pixel mean", "max", "candidates/pixel mean", "max", "timed"]


def _rows(runs):
    rows = []
    for r in runs:
        if "error" in r:
            rows.append([r["label"], "ERROR " + r["error"][:100]] + ["-"] * (len(HEAD) - 2))
            continue
        s, st = r["summary"], r.get("light_stats", {})
        rows.append([r["label"], f(s["assign_ms"]), f(s["build_ms"]), f(s["shading_ms"]), f(s["lighting_total_ms"]),
                     f(s["frame_gpu_ms"]), f(st.get("lights_mean"), 1), st.get("lights_max", "-"),
                     f(st.get("candidates_mean"), 1), st.get("candidates_max", "-"), r.get("frames_timed")])
    return rows


def markdown(res) -> list:
    out = ["## Lights: clustered shading against the light count\n",
           f"Constant-overlap field: {res['overlap']} lights reach each floor point at every count "
           "(benzin/bench/light_scenes.py); GPU medians.\n", _table(HEAD, _rows(res["field"]))]
    if res.get("light_loop"):
        out += ["### The light loop: direct against compacted (RenderSettings.light_loop)\n",
                _table(HEAD, _rows(res["light_loop"]))]
    if res.get("scene_C"):
        out += ["### Scene C (scene A with N lights)\n", _table(HEAD, _rows(res["scene_C"]))]
    if res.get("moving"):
        rows = [[r["label"], f(p(r, "update_ms", "median")), f(p(r, "cpu_encode_ms", "median")),
                 f(r["summary"]["lighting_total_ms"]), f(r["summary"]["frame_gpu_ms"])]
                for r in res["moving"] if "error" not in r]
        out += ["### Every light moved from numpy each frame\n",
                _table(["config", "app update ms", "CPU frame ms (repack + upload + encode)", "lighting + culling ms",
                        "frame GPU ms"], rows)]
    if res.get("one_point"):
        out += ["### A stiff case: every light at one point\n", _table(HEAD, _rows(res["one_point"]))]
    if res.get("cutoff"):
        rows = []
        for r in res["cutoff"]:
            if "error" in r:
                rows.append([r["label"], "ERROR " + r["error"][:100], "-", "-", "-"])
                continue
            e = r.get("errors") or {}
            rows.append([r["cutoff"], f(r["summary"]["lighting_total_ms"]), f(e.get("hdr_psnr_db"), 2),
                         f(e.get("hdr_max_abs"), 5), f(p(r, "light_stats", "lights_mean"), 1)])
        out += ["### Unranged lights: the irradiance cutoff knob, error against the exact image (cutoff 0)\n",
                _table(["cutoff (lux)", "lighting + culling ms", "HDR PSNR dB", "HDR max abs", "lights/pixel"], rows)]
    m = res.get("memory")
    if m:
        out.append(f"Cluster memory at this size for {m['light_capacity']:,} lights: {m['cells']:,} cells in "
                   f"{m['levels']} levels, {m['index_entries']:,} index entries, {m['total_bytes'] / 2**20:.1f} MiB "
                   f"({m['bytes_per_light']} B per light, {m['bytes_per_cell']} B per cell).\n")
    u = res.get("upload")
    if u:
        rows = [u["all_fields"], u["positions"], u["unchanged"]]
        out += [f"### Light upload ({u['lights']:,}-light PointLightArray: wall ms / process CPU ms / wall ms "
                "until the GPU has done it, bytes)\n",
                _table(["first", "all fields changed", "positions changed (GPU split)", "nothing changed"],
                       [[f(u["first_ms"])] + [f"{f(r['median_ms'])} / {f(r.get('cpu_ms'))} / {f(r.get('done_ms'))}, "
                                              f"{r['bytes']:,} B" for r in rows]])]
    return out
