"""results.json -> the markdown tables of the CPU-side suites (cpu, transforms, readback, firstframe)."""

from __future__ import annotations

from .timing import p


def _f(v, nd=3):
    return "-" if v is None else (f"{v:.{nd}f}" if isinstance(v, float) else str(v))


def _table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    return "\n".join(out + ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]) + "\n"


def _err(r, width):
    return [r.get("label"), "ERROR " + str(r.get("error"))[:100]] + ["-"] * (width - 2)


def markdown(res) -> list:
    md = []
    if res.get("cpu"):
        rows = [_err(r, 8) if "error" in r else
                [r["label"], r.get("draws"), _f(p(r, "idle_cpu_ms", "median")), _f(p(r, "idle_cpu_ms", "p95")),
                 _f(p(r, "idle_thread_cpu_ms", "median")), _f(p(r, "pipelined_cpu_ms", "median")),
                 p(r, "calls", "python"), p(r, "calls", "wgpu")]
                for r in res["cpu"]]
        md += ["## Frame CPU cost, static scenes (render() after a GPU sync = idle; back to back = pipelined)\n",
               _table(["config", "draws", "idle ms median", "p95", "thread CPU ms", "pipelined ms", "Python calls",
                       "wgpu calls"], rows)]
    if res.get("transforms"):
        rows = [_err(r, 7) if "error" in r else
                [r["label"], _f(p(r, "update_ms", "median")), _f(p(r, "idle_cpu_ms", "median")),
                 _f(p(r, "idle_thread_cpu_ms", "median")),
                 _f((p(r, "update_ms", "median") or 0) + (p(r, "idle_cpu_ms", "median") or 0)),
                 _f(p(r, "pipelined_cpu_ms", "median")), _f(p(r, "idle_cpu_ms", "p95"))]
                for r in res["transforms"]]
        md += ["## Moving many objects: CPU ms per frame (app update + render)\n",
               _table(["config", "update ms", "render ms (idle)", "render thread CPU ms", "update + render ms",
                       "render ms (pipelined)", "render p95"], rows)]
    if res.get("readback"):
        rows = []
        for r in res["readback"]:
            if "error" in r:
                rows.append(_err(r, 7))
                continue
            for name, o in r["outputs"].items():
                rows.append([f"{r['size'][0]}x{r['size'][1]}", name, _f(o["fps"], 1), _f(o["mb_per_frame"], 1),
                             _f(r["render_only_fps"], 1), _f(r["gpu_bound_fps"], 1), _f(o["of_gpu_bound"], 3)])
        md += ["## Frames/s with read-back to numpy (render_many, ring of 3 staging buffers)\n",
               _table(["size", "outputs", "fps incl. read-back", "MB per frame", "render-only fps",
                       "GPU-only fps (timestamps)", "share of GPU-only"], rows)]
    if res.get("firstframe"):
        rows = [_err(r, 9) if "error" in r else
                [r["label"], _f(r["first_frame_s"]), _f(r["load_s"]), _f(r["first_render_s"]), _f(r["second_frame_s"]),
                 _f(r["import_s"], 2), _f(r["device_s"]), _f(r["process_s"], 2),
                 f"{r['pipelines']} / env {'disk' if r['env_from_disk'] else 'built'}"]
                for r in res["firstframe"]]
        size = next((r["size"] for r in res["firstframe"] if "size" in r), "?")
        md += [f"## First frame in a fresh process, {size} (cold = empty benzin cache)\n",
               _table(["run", "first frame s", "load s", "first render s", "second model s", "import s", "device s",
                       "process s", "pipelines / environment"], rows)]
    return md
