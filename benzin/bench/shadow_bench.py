"""Shadows: each knob's GPU time against its error from a ray-traced reference, and the cost of sun
shadows on scene A.

Knob rows (``benzin bench --scene knobs``; ``--knobs shadow`` runs only these): each knob varied
alone on one of the issue's scenes (benzin.bench.shadow_scenes), the others at their defaults.
GPU time is measured at the bench size (``timing.measure``: median and p95 of the frame, and of the
shadow and lighting passes); the error at ERROR_SIZE against the CPU ray-traced reference
(benzin.bench.shadow_reference; the bench size where that is smaller), traced once per scene: the
share of pixels whose shadowing disagrees, false shadows (acne) and leaks (peter-panning) apart, the
mean visibility error, and for PCSS the penumbra's error against an area light (the sun's disc of
SOFT_SUN degrees, 64 rays a pixel).

Cost rows (``--scene shadows``): scene A at the bench size with a 3 lux sun, without shadows and
with them at several settings; the shadow cost is the shadow pass plus what the lighting pass gains.
"""

from __future__ import annotations

import time

import numpy as np

from . import shadow_reference as R
from . import shadow_scenes as SC
from .runner import make_renderer, new_device, run_config, say
from .timing import measure, p

ERROR_SIZE = (480, 270)
SOFT_SUN = 2.0  # degrees: a sun wide enough that its penumbra spans pixels at ERROR_SIZE
AREA_SAMPLES = 64


def _grazing_sphere():
    el = np.radians(8.0)
    return SC.sphere_over_plane((np.cos(el), -np.sin(el), 0.0), eye=(0.0, 4.0, 6.0), plane=40.0,
                                target=(6.0, 0.0, 0.0))


def _soft_sphere():
    case = SC.sphere_over_plane((0.3, -1.0, 0.2))
    case.light.size = np.radians(SOFT_SUN)
    return case


# knob -> (scene builder, [(row label, ShadowSettings fields)], reference samples)
SHADOW_KNOBS = {
    "shadow_resolution": (lambda: SC.helmet_floor(),
                          [(str(v), {"resolution": v}) for v in (4096, 2048, 1024, 512)], 1),
    "shadow_cascades": (lambda: SC.helmet_floor(),
                        [(str(v), {"cascades": v}) for v in (4, 3, 2, 1)], 1),
    "shadow_taps": (lambda: SC.helmet_floor(),
                    [(str(v), {"taps": v}) for v in (32, 16, 8, 4, 1)], 1),
    "shadow_filter": (_soft_sphere, [("pcss", {"filter": "pcss", "sun_angle": SOFT_SUN}),
                                     ("pcf r=1.5", {"filter": "pcf"}), ("pcf r=4", {"filter": "pcf", "radius": 4.0})],
                      AREA_SAMPLES),
    "shadow_atlas": (lambda: SC.point_room(),
                     [(str(v), {"atlas": v}) for v in (8192, 4096, 2048, 1024)], 1),
    "shadow_bias": (_grazing_sphere, [(f"x{k:g}", {"bias": k, "slope_bias": k, "normal_bias": k})
                                      for k in (0.0, 0.5, 1.0, 2.0, 4.0)], 1),
}


class _Spec:
    """What timing.measure needs of a scene."""

    def __init__(self, case):
        self.world, self.camera, self.load_s = case.world, case.camera, 0.0


def _timed(opts, dev, case, settings, shadows="all"):
    from ..render.shadows.config import ShadowSettings

    r = make_renderer(dev, opts.size, tonemap="none", ambient=0.0, cube_size=32, shadows=shadows,
                      shadow=ShadowSettings(**settings))
    res = measure(r, _Spec(case), frames=min(opts.frames, 60), warmup=min(opts.warmup, 10), sync_frames=3,
                  budget_s=min(opts.budget_s, 6.0))
    row = {"gpu_median_ms": p(res, "gpu_total_ms", "median"), "gpu_p95_ms": p(res, "gpu_total_ms", "p95"),
           "shadow_pass_ms": p(res, "gpu_pass_ms", "shadow", "median"),
           "lighting_pass_ms": p(res, "gpu_pass_ms", "lighting", "median"),
           "cpu_median_ms": p(res, "cpu_encode_ms", "median"),
           "atlas": list(r.shadows.features.atlas) if r.shadows.features else None,
           "tiles": len(r.shadows.render_views), "cascades": r.shadows.cascades}
    r.close()
    return row


def run_shadow_knobs(opts, knobs=None) -> dict:
    from ..render.renderer import Renderer
    from ..render.settings import RenderSettings
    from ..render.shadows.config import ShadowSettings

    out = {}
    dev = new_device()
    for knob, (build, rows, samples) in SHADOW_KNOBS.items():
        if knobs and knob not in knobs and "shadow" not in knobs:
            continue
        case = build()
        size = min(ERROR_SIZE, tuple(opts.size), key=lambda wh: wh[0] * wh[1])  # a smoke run stays small
        t0 = time.perf_counter()
        ref = R.trace_reference(case.world, case.camera, size, case.light, samples=samples)
        trace_s = time.perf_counter() - t0
        entries = []
        for label, settings in rows:
            try:
                row = {"value": label, "settings": settings, **_timed(opts, dev, case, settings)}
                r = Renderer(dev, size, RenderSettings(tonemap="none", ambient=0.0, cube_size=32,
                                                             shadow=ShadowSettings(**settings)), timers=False,
                             keep_gbuffer=True)
                ours = R.renderer_visibility(r, case.world, case.camera)
                row["errors"] = R.compare(ours, ref)
                if knob == "shadow_bias":
                    row["analytic"] = SC.sphere_metrics(ours, ref, case.light.direction)
                r.close()
            except Exception as exc:  # noqa: BLE001  (one broken row must not end the run)
                row = {"value": label, "settings": settings, "error": f"{type(exc).__name__}: {exc}"}
            say(opts, f"  {knob}={label}: gpu {row.get('gpu_median_ms')} ms (shadow pass "
                      f"{row.get('shadow_pass_ms')}), disagree {p(row, 'errors', 'disagree_share')}")
            entries.append(row)
        out[knob] = {"scene": case.name, "reference": f"ray traced at {size[0]}x{size[1]}, "
                     f"{samples} ray(s) a pixel", "trace_s": round(trace_s, 2), "rows": entries}
    return out


# --- the cost of sun shadows on scene A -------------------------------------------------------
COST_ROWS = [
    ("sun, no shadows", "none", {}),
    ("sun shadows (defaults: 4 x 1024, 16 taps)", "all", {}),
    ("4 cascades x 2048", "all", {"resolution": 2048}),
    ("2 cascades x 1024", "all", {"cascades": 2}),
    ("4 x 1024, 4 taps", "all", {"taps": 4}),
    ("4 x 1024, PCSS", "all", {"filter": "pcss"}),
    ("sun + the 4 most important point lights", "all", {"important_lights": 4}),
]


def run_shadow_cost(opts, assets) -> dict:
    from . import scenes as S
    from ..render.settings import Sun
    from ..render.shadows.config import ShadowSettings

    rows = []
    for label, mode, knobs in COST_ROWS:
        settings = {"lighting": "compute", "shadows": mode, "shadow": ShadowSettings(**knobs),
                    "sun": Sun(direction=(-0.4, -1.0, -0.5), intensity=3.0)}
        res = run_config(opts, f"shadows: {label}", lambda: S.scene_a(192, assets, intensity=S.IMAGE_INTENSITY),
                         settings, frames=min(opts.frames, 100))
        res["settings"] = {"shadows": mode, **knobs}
        rows.append({"label": label, **{k: res.get(k) for k in ("gpu_total_ms", "gpu_pass_ms", "cpu_encode_ms",
                                                                 "memory", "error", "settings")}})
    base = rows[0]
    base_light = p(base, "gpu_pass_ms", "lighting", "median") or 0.0
    for r in rows[1:]:
        sp, lp = p(r, "gpu_pass_ms", "shadow", "median"), p(r, "gpu_pass_ms", "lighting", "median")
        r["shadow_cost_ms"] = None if sp is None or lp is None else round(sp + lp - base_light, 4)
        atlas = p(r, "memory", "resources", "shadow.atlas", "bytes")
        r["atlas_mib"] = None if atlas is None else round(atlas / 2**20, 1)
    return {"scene": "A (192 lights + a 3 lux sun)", "target_ms": 0.5, "rows": rows}


def markdown(res) -> str:
    """The shadow sections of results.md."""
    md = []
    if res.get("shadow_knobs"):
        md.append("## Shadow knobs: GPU time against error from a ray-traced reference\n")
        for knob, k in res["shadow_knobs"].items():
            md.append(f"**{knob}** on {k['scene']} (reference: {k['reference']}, traced in {k['trace_s']} s)\n")
            head = ["value", "GPU ms", "shadow pass ms", "lighting ms", "disagree %", "false shadow %",
                    "leak %", "mean abs", "penumbra mean abs", "edge px"]
            lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            for r in k["rows"]:
                if "error" in r:
                    lines.append(f"| {r['value']} | ERROR: {r['error'][:80]} |" + " |" * (len(head) - 2))
                    continue
                e = r["errors"]
                cells = [r["value"], r["gpu_median_ms"], r["shadow_pass_ms"], r["lighting_pass_ms"],
                         _pct(e["disagree_share"]), _pct(e["false_shadow_share"]), _pct(e["leak_share"]),
                         e["mean_abs_error"], e["penumbra_mean_abs_error"], e["max_edge_distance_px"]]
                lines.append("| " + " | ".join("-" if c is None else str(c) for c in cells) + " |")
            md.append("\n".join(lines) + "\n")
    if res.get("shadows"):
        c = res["shadows"]
        md.append(f"## Shadow cost on scene {c['scene']} (target <= {c['target_ms']} ms for sun shadows)\n")
        head = ["config", "GPU ms median", "shadow pass ms", "lighting ms", "shadow cost ms", "atlas MiB"]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in c["rows"]:
            if r.get("error"):
                lines.append(f"| {r['label']} | ERROR: {r['error'][:80]} | | | | |")
                continue
            cells = [r["label"], p(r, "gpu_total_ms", "median"), p(r, "gpu_pass_ms", "shadow", "median"),
                     p(r, "gpu_pass_ms", "lighting", "median"), r.get("shadow_cost_ms"), r.get("atlas_mib")]
            lines.append("| " + " | ".join("-" if v is None else str(v) for v in cells) + " |")
        md.append("\n".join(lines) + "\n")
    return "\n".join(md)


def _pct(v):
    return None if v is None else round(100 * v, 3)
