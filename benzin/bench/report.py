"""results.json -> results.md (tables) and PNG plots (matplotlib, optional: skipped with a note)."""

from __future__ import annotations

from .timing import p

THESIS = "thesis (DX12, 1920x1080): scene A 192 lights RTX 3060 2.325 ms, RX 6800 0.769 ms; 6 lights 2.564 / 1.25 ms"


def f(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def mib(b):
    return "-" if b is None else f"{b / 2**20:.1f}"


def _table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def antialias_table(k) -> str:
    """The antialias knob: GPU time against error versus the jittered 64-spp reference, all and edge pixels."""
    rows = []
    for r in k["rows"]:
        e = r.get("errors") or {}
        aa_ms = [v for k_, v in (r.get("gpu_pass_ms") or {}).items() if k_ in ("aa.resolve", "fxaa") and v is not None]
        rows.append([r["value"], f(r["gpu_median_ms"]), f(r["gpu_p95_ms"]), f(sum(aa_ms)) if aa_ms else "-",
                     f(e.get("ldr_psnr_db"), 2), f(e.get("edge_ldr_psnr_db"), 2), f(e.get("edge_ldr_mean_abs"), 2),
                     f(e.get("hdr_psnr_db"), 2), f(e.get("edge_hdr_psnr_db"), 2), f(e.get("ldr_psnr_bh_db"), 2),
                     mib(r.get("peak_bytes")), r.get("error", "")[:80]])
    edges = next((r["errors"] for r in k["rows"] if r.get("errors")), {})
    return (f"### antialias (reference: {k['reference']}; edge pixels: 64-sample 8-bit luma spread > "
            f"{k.get('edge_spread')}, {f(edges.get('edge_share'), 4)} of the image)\n\n"
            + _table(["mode", "GPU ms", "GPU p95", "AA pass ms", "8-bit PSNR dB", "edge 8-bit PSNR dB",
                      "edge 8-bit mean abs", "HDR PSNR dB", "edge HDR PSNR dB", "8-bit PSNR dB vs BH-filtered ref",
                      "graph MiB", "error"], rows))


def scene_rows(runs):
    rows = []
    for r in runs:
        if "error" in r:
            rows.append([r.get("label"), "ERROR: " + r["error"][:120]] + ["-"] * 8)
            continue
        passes = ", ".join(f"{k} {v['median']:.3f}" for k, v in r["gpu_pass_ms"].items() if v.get("median") is not None)
        rows.append([r["label"], f(p(r, "gpu_total_ms", "median")), f(p(r, "gpu_total_ms", "p95")),
                     f(p(r, "cpu_encode_ms", "median")), f(p(r, "wall_synced_ms", "median")), f(r.get("first_frame_s"),
                                                                                                2),
                     mib(p(r, "memory", "peak_bytes")), f"{r.get('triangles', 0):,}",
                     f"{r.get('frames_timed')}", passes])
    return rows


SCENE_HEAD = ["config", "GPU ms median", "GPU ms p95", "CPU encode ms", "wall+sync ms", "first frame s",
              "graph MiB", "triangles", "frames timed", "GPU ms per pass (median)"]


def markdown(res) -> str:
    m = res["meta"]
    md = [f"# benzin benchmark: {m['device']} ({m['backend']}), {m['size'][0]}x{m['size'][1]}\n",
          f"started {m['started']}, {m['frames']} frames after {m['warmup']} warm-up, "
          f"GPU timer mode {m['timer_mode']}, "
          f"assets: {m['assets']}, total {m.get('total_s')} s. {THESIS}.\n"]
    if "llvmpipe" in str(m["device"]).lower() or "lavapipe" in str(m["device"]).lower():
        md.append("**CPU software rendering (lavapipe): these numbers say nothing about GPU performance.**\n")
    ac = res.get("scenes_AC", [])
    a = [r for r in ac if r.get("scene_id") == "A"]
    if a:
        md += ["## Scene A: DamagedHelmet + BoomBox + light grid + environment\n", _table(SCENE_HEAD, scene_rows(a))]
    if any(r.get("scene_id") == "C" for r in ac):
        md += ["## Scene C: light scaling (scene A with N lights)\n", _table(SCENE_HEAD, scene_rows(ac))]
    if res.get("lighting_decision"):
        d = res["lighting_decision"]
        rows = [[n, f(v["compute_ms"]), f(v["fragment_ms"]), v["faster"] or "-",
                 f(v["speedup"], 2)] for n, v in d["per_light_count"].items()]
        md += ["## Lighting variant (GPU ms median)\n",
               _table(["lights", "compute", "fragment", "faster", "speed-up"], rows),
               f"\nRecommended default for this adapter: **{d['recommended_default']}**\n"]
    for key in ("orbit", "orbit_default"):
        if res.get(key):
            from .orbit import markdown as orbit_markdown

            md += ["\n".join(orbit_markdown(res[key]))]
    if res.get("scene_B"):
        md += ["## Scene B: heavy geometry (>= 1M triangles) + 192 lights\n",
               _table(SCENE_HEAD, scene_rows(res["scene_B"]))]
        notes = [n for r in res["scene_B"] for n in p(r, "scene", "notes", default=[])]
        if notes:
            md.append("Note: " + "; ".join(sorted(set(notes))) + "\n")
    if res.get("knobs"):
        md += knobs_markdown(res["knobs"])
    if res.get("instances"):
        rows = []
        for r in res["instances"]:
            if "error" in r:
                rows.append([r["label"], "ERROR " + r["error"][:80], "-", "-", "-", "-"])
                continue
            rows.append([r["instances"], "dynamic" if r["dynamic"] else "static", f(p(r, "cpu_encode_ms", "median")),
                         f(p(r, "cpu_encode_ms", "p95")), f(p(r, "update_ms", "median")),
                         f(p(r, "gpu_total_ms", "median"))])
        md += ["## CPU encode scaling (instances of a 12-triangle cube, one entity each)\n",
               _table(["instances", "transforms", "CPU encode ms median", "CPU encode p95", "app update ms (dynamic)",
                       "GPU ms"], rows)]
    if res.get("animation"):
        rows = []
        for r in res["animation"]:
            if "error" in r:
                rows.append([r["label"], "ERROR " + r["error"][:80]] + ["-"] * 5)
                continue
            rows.append([r["label"], f(p(r, "frame_ms", "median")), f(p(r, "frame_ms", "p95")),
                         f(p(r, "frame_cpu_ms", "median")), f(p(r, "evaluate_ms", "median")),
                         f(p(r, "matrices_ms", "median")), r["frames_timed"]])
        md += ["## Animation: CPU ms per frame (channels + hierarchy + joint palettes, all instances)\n",
               _table(["config", "ms median", "ms p95", "CPU ms median", "evaluate ms", "matrices ms", "frames"], rows)]
    if res.get("animation_gpu"):
        rows = []
        for r in res["animation_gpu"]:
            if "error" in r:
                rows.append([r["label"], "ERROR " + r["error"][:80]] + ["-"] * 7)
                continue
            met = ", ".join(f"{k} {'yes' if t['met'] else 'no'}" for k, t in r["targets"].items())
            rows.append([r["label"], f"{r['deformed_vertices_per_frame']:,}", f(p(r, "deform_gpu_ms", "median")),
                         f(p(r, "deform_gpu_ms", "p95")), f(p(r, "gpu_total_ms", "median")),
                         f(p(r, "cpu_ms", "median")), f(p(r, "cpu_ms", "p95")),
                         f(p(r, "render_cpu_ms", "median")), met])
        size = next((r["size"] for r in res["animation_gpu"] if "size" in r), ["?", "?"])
        md += [f"## Animation on the GPU: the deformation pass, every vertex re-deformed each frame "
               f"({size[0]}x{size[1]})\n",
               _table(["config", "vertices/frame", "deform GPU ms", "deform p95", "GPU frame ms", "CPU animate+sync ms",
                       "CPU p95", "render() CPU ms", "targets (<= 1 ms GPU, <= 2 ms CPU) met"], rows)]
    if res.get("geometry"):
        md += geometry_markdown(res["geometry"])
    if res.get("outputs"):
        rows = []
        for r in res["outputs"]:
            if "error" in r:
                rows.append([r.get("geometry", "-"), r["label"], "ERROR " + r["error"][:80]] + ["-"] * 5)
                continue
            names = ", ".join(r["outputs"]) if len(r["outputs"]) < 4 else f"{len(r['outputs'])} outputs"
            rows.append([r.get("geometry", "-"), r["set"], names,
                         f(p(r, "gpu_total_ms", "median")), f(p(r, "gpu_total_ms", "p95")),
                         f(p(r, "readback_ms", "median")), mib(r.get("output_bytes")), " > ".join(r["live_passes"])])
        head = ["geometry", "set", "outputs", "GPU ms median", "GPU p95", "read-back ms median", "MiB read", "plan"]
        md += ["## Outputs: GPU ms per frame and read-back + decode ms per set (scene A, compute lighting)\n",
               _table(head, rows)]
    if res.get("peer"):
        rows = []
        for r in res["peer"]:
            g = (f(r.get("pygfx_wall_synced_ms")) if not r.get("pygfx_error")
                 else "cannot render: " + str(r["pygfx_error"])[:100])
            rows.append([r.get("lights"), f(r.get("benzin_wall_synced_ms")), f(r.get("benzin_gpu_ms")), g,
                         f(r.get("ratio_pygfx_over_benzin"), 2), f(r.get("benzin_first_frame_s"), 2),
                         f(r.get("pygfx_first_frame_s"), 2)])
        md += ["## Peer: pygfx 0.17 (1 spp, ppaa none, pixel_scale 1), wall time of draw + 1-pixel read-back\n",
               _table(["lights", "benzin wall+sync ms", "benzin GPU ms", "pygfx wall+sync ms", "pygfx / benzin",
                       "benzin first frame s", "pygfx first frame s"], rows)]
    from .report_cpu import markdown as cpu_markdown

    md += cpu_markdown(res)
    if res.get("shadow_knobs") or res.get("shadows"):
        from .shadow_bench import markdown as shadow_markdown

        md.append(shadow_markdown(res))
    return "\n".join(md)


def plots(res, out_dir) -> list:
    """Write PNG plots; returns notes (what was written, or why not)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception as exc:  # noqa: BLE001
        return [f"plots skipped: matplotlib is not available ({type(exc).__name__}: {exc})"]
    notes = []

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(out_dir / name, dpi=110)
        plt.close(fig)
        notes.append(f"plot: {name}")

    runs = [r for r in res.get("scenes_AC", []) + res.get("scene_B", []) if "error" not in r and r.get("gpu_pass_ms")]
    if runs:
        fig, ax = plt.subplots(figsize=(10, 0.4 * len(runs) + 1.5))
        names = sorted({k for r in runs for k in r["gpu_pass_ms"]})
        left = [0.0] * len(runs)
        for name in names:
            vals = [p(r, "gpu_pass_ms", name, "median", default=0.0) or 0.0 for r in runs]
            ax.barh([r["label"] for r in runs], vals, left=left, label=name)
            left = [a + b for a, b in zip(left, vals)]
        ax.set_xlabel("GPU ms (median per pass)")
        ax.legend(fontsize=7, loc="lower right")
        save(fig, "passes.png")
    ac = [r for r in res.get("scenes_AC", []) if "error" not in r]
    if ac:
        fig, ax = plt.subplots(figsize=(6, 4))
        for mode in sorted({r["mode"] for r in ac}):
            pts = sorted((max(r["light_count"], 1), p(r, "gpu_total_ms", "median")) for r in ac if r["mode"] == mode)
            ax.plot([x for x, _ in pts], [y for _, y in pts], "o-", label=f"{mode} (GPU)")
            pts = sorted((max(r["light_count"], 1), p(r, "cpu_encode_ms", "median")) for r in ac if r["mode"] == mode)
            ax.plot([x for x, _ in pts], [y for _, y in pts], "x--", alpha=0.6, label=f"{mode} (CPU encode)")
        ax.set_xscale("log")
        ax.set_xlabel("point lights (0 plotted at 1)")
        ax.set_ylabel("ms per frame (median)")
        ax.legend(fontsize=8)
        save(fig, "light_scaling.png")
    if res.get("knobs"):
        ks = list(res["knobs"].items())
        fig, axes = plt.subplots(1, len(ks), figsize=(4 * len(ks), 3.5), squeeze=False)
        for ax, (knob, k) in zip(axes[0], ks):
            for r in k["rows"]:
                e = r.get("errors") or {}
                y = e.get("ldr_psnr_db")
                if r["gpu_median_ms"] is None or not r.get("errors"):
                    continue
                y = 100.0 if y is None else y  # identical images plotted at 100 dB
                ax.plot(r["gpu_median_ms"], y, "o")
                ax.annotate(str(r["value"]), (r["gpu_median_ms"], y), fontsize=8)
            ax.set_title(knob)
            ax.set_xlabel("GPU ms")
            ax.set_ylabel("8-bit PSNR dB (ref = 100)")
        save(fig, "knobs.png")
    inst = [r for r in res.get("instances", []) if "error" not in r]
    if inst:
        fig, ax = plt.subplots(figsize=(6, 4))
        for dyn in (False, True):
            pts = sorted((r["instances"], p(r, "cpu_encode_ms", "median"),
                          p(r, "gpu_total_ms", "median")) for r in inst if r["dynamic"] == dyn)
            tag = "dynamic" if dyn else "static"
            ax.plot([a for a, _, _ in pts], [b for _, b, _ in pts], "o-", label=f"CPU encode, {tag}")
            ax.plot([a for a, _, _ in pts], [c for _, _, c in pts], "x--", label=f"GPU, {tag}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("instances")
        ax.set_ylabel("ms per frame (median)")
        ax.legend(fontsize=8)
        save(fig, "instances.png")
    peer = [r for r in res.get("peer", []) if r.get("lights") is not None]
    if peer:
        fig, ax = plt.subplots(figsize=(6, 4))
        xs = list(range(len(peer)))
        ax.bar([x - 0.2 for x in xs], [r.get("benzin_wall_synced_ms") or 0 for r in peer], 0.4, label="benzin")
        ax.bar([x + 0.2 for x in xs], [r.get("pygfx_wall_synced_ms") or 0 for r in peer], 0.4, label="pygfx 0.17")
        for x, r in zip(xs, peer):
            if r.get("pygfx_error"):
                ax.text(x + 0.2, 0, "cannot\nrender", ha="center", va="bottom", fontsize=7)
        ax.set_xticks(xs, [f"{r['lights']} lights" for r in peer])
        ax.set_ylabel("wall ms (draw + 1-pixel sync), median")
        ax.legend()
        save(fig, "peer.png")
    return notes


def geometry_markdown(rows) -> list:
    """The geometry suite's table (benzin/bench/geometry.py)."""
    table = []
    for r in rows:
        m = r["modes"]
        px = r.get("pixels", {})
        c, v = m["compute"]["stage_ms"], m["visibility"]["stage_ms"]
        frame = " / ".join(f(m[k].get("gpu_total_ms"), 1) for k in ("raster", "visibility", "compute"))
        table.append([r["scene_id"], f"{r['size'][0]}x{r['size'][1]}", f"{m['raster'].get('triangles') or 0:,}",
                      f(m["raster"]["stage_ms"]), f(v), f(c), f(v / c, 2) if c and v else "-", frame,
                      f(px.get("differ_share", None), 5) if "differ_share" in px else px.get("error", "-")[:60],
                      px.get("unexplained", "-")])
    return ["## Geometry stage: raster / visibility / compute (GPU ms, median)\n",
            _table(["scene", "size", "triangles", "raster", "visibility", "compute", "vis / compute",
                    "frame: raster / vis / compute", "pixels differing (compute vs hardware ids)",
                    "not edge or tie"], table),
            "\nStage = the passes before the lighting; frame = every pass. (lavapipe defers a render pass's "
            "rasterization to the next flush, so there a render pass's time partly lands in the pass after it: "
            "compare frames there.)\n"]


def knobs_markdown(knobs) -> list:
    """The knobs suite (benzin/bench/knobs.py): each row against its knob's 64-spp reference."""
    md = ["## Quality knobs: GPU time against error from a converged reference\n",
          "Each row against the 64-spp render of the knob's reference value (HDR PSNR peak = the reference's "
          "p99); the reference's residual is its quarter grid against the whole.\n"]
    for knob, k in knobs.items():
        if knob == "antialias":  # its own table (bench/antialias.py)
            md.append(antialias_table(k))
            continue
        rows = []
        for r in k["rows"]:
            e = r.get("errors") or {}
            inf = "inf" if r.get("errors") else "-"
            spread = f"{f(r.get('gpu_p5_ms'))}..{f(r.get('gpu_p95_ms'))}"
            rows.append([f"{r['value']}{' (ref)' if r['reference'] else ''}", f(r["gpu_median_ms"]), spread,
                         f(r.get("frames_timed")), f(e.get("hdr_psnr_db"), 2) if e.get("hdr_psnr_db") else inf,
                         f(e.get("ldr_psnr_db"), 2) if e.get("ldr_psnr_db") else inf, f(e.get("ldr_max_abs"), 1),
                         f(e.get("ldr_pixels_differing"), 4), mib(r.get("peak_bytes")), r.get("error", "")[:80]])
        res_ = k.get("reference_residual") or {}
        head = (f"### {knob} (reference {k['reference']} at {k.get('reference_spp')} spp; residual "
                f"HDR {f(res_.get('hdr_psnr_db'), 2)} dB, 8-bit {f(res_.get('ldr_psnr_db'), 2)} dB)\n")
        if k.get("reference_error"):
            head += f"\nreference failed: {k['reference_error'][:120]}\n"
        if "meets_target" in k:
            head += f"\ntarget >= {k['target_db']} dB 8-bit: {'met' if k['meets_target'] else 'NOT met'}\n"
        md += [head, _table(["value", "GPU ms", "GPU p5..p95", "frames", "HDR PSNR dB (p99 peak)", "8-bit PSNR dB",
                             "8-bit max abs", "pixels differing", "graph MiB", "error"], rows)]
    return md
