"""Error against run time against ground truth: every knob that trades quality for speed.

Each knob is varied alone on scene A (192 lights at the default scene's 0.35 cd so the image is not
washed out; other knobs at their defaults). Every row's error is measured against a CONVERGED
reference, not against another setting: the knob's reference value rendered with 64 samples per
pixel (``reference.render_supersampled``), whose own residual is reported. For the environment knobs
the reference value is itself the converged estimator: 4096 prefilter samples (Monte Carlo IBL),
the 512 cube, 8 specular mips. Errors: linear HDR PSNR with the reference's p99 as peak, 8-bit PSNR
and counts (``knob_metrics``); timings: GPU ms median with p5..p95 from >= 30 timed frames.

The rows are data: ``KNOBS`` (name -> ``Knob``). Another workstream adds a knob with ``add_knob``
(the anti-aliasing modes do), nothing else changes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import scenes as S
from .knob_metrics import image_errors, psnr  # noqa: F401 (psnr: bench/antialias.py imports it from here)
from .reference import render_supersampled
from .runner import run_config, say
from .timing import p

REFERENCE_SPP = 64
MIN_TIMED_FRAMES = 30
DEFAULT_TARGET_DB = 35.0  # the default settings of scene A within 35 dB (8-bit) of the 64-spp reference


@dataclass
class Knob:
    """One knob: its values, the value whose 64-spp render is the truth, and how a value becomes
    (renderer settings, scene_a keyword arguments)."""

    name: str
    values: tuple
    reference: object
    configure: object = None  # value -> (settings, scene kwargs); None: {name: value}
    note: str = ""
    spp: int = REFERENCE_SPP

    def config(self, value):
        settings, scene = {}, {"intensity": S.IMAGE_INTENSITY, "range_": S.THESIS_RANGE}
        if self.configure is None:
            settings[self.name] = value
        else:
            s, sc = self.configure(value)
            settings.update(s)
            scene.update(sc)
        return settings, scene


KNOBS: dict = {}


def add_knob(knob: Knob):
    """Register a row family (the table the bench runs, in insertion order)."""
    KNOBS[knob.name] = knob
    return knob


def _cutoff(v):
    return {"light_cutoff": float(v)}, {"range_": 0.0}  # on lights with NO range


def _range(v):
    return {}, {"range_": 0.0 if v == "none" else float(v)}


def _raster(name):
    # the encodings are the raster G-buffer's (the visibility path stores rgba16float)
    return lambda v: ({name: v, "geometry": "raster"}, {})


add_knob(Knob("default", ("default",), "default", lambda v: ({}, {}),
              note="the default settings against their own 64-spp render (goal: >= 35 dB 8-bit at 1080p)"))
add_knob(Knob("render_scale", (1.0, 0.75, 0.5), 1.0))
add_knob(Knob("normal_encoding", ("xyz16f", "oct16f", "oct8"), "xyz16f", _raster("normal_encoding"),
              note="float32-exact normals are not a G-buffer format here: xyz16f is the finest"))
add_knob(Knob("light_cutoff", (0.0, 0.01, 0.05, 0.2), 0.0, _cutoff))
add_knob(Knob("light_range", ("none", 4.0), "none", _range))
add_knob(Knob("cube_size", (512, 256, 128, 64), 512))
add_knob(Knob("prefilter_samples", (4096, 256, 64, 32, 16), 4096,
              note="samples at specular mip 1, x2 per mip; 4096: the converged prefilter (every mip 4096)"))
add_knob(Knob("specular_mips", (8, 6, 4), 8))
add_knob(Knob("geometry", ("raster", "visibility"), "raster"))
add_knob(Knob("specular_aa", (True, False), False,
              note="the truth is the unfiltered BRDF integrated over the pixel (off, 64 spp)"))
add_knob(Knob("dfg", ("table", "fit"), "table",
              note="table: the float64 DFG of the glTF BRDF (furnace within 0.3 %); fit: Karis 2014 (furnace: metal "
                   "46 % off at roughness 1; test_ibl_energy.py)"))


# The HDR target's format at scene A's own brightness, and with every light and the sky x 1e5 at EV 0 (radiance
# beyond rgba16float's 65000 where lit: what read_hdr / EXR output keeps). On adapters without float32-filterable
# and -blendable (OpenGL llvmpipe) the rgba32float rows are a ConfigError, reported as the row's error.
BRIGHT = 1e5
add_knob(Knob("hdr_format", ("rgba32float", "rgba16float"), "rgba32float",
              note="the 8-bit image is pre-exposed (the same in both); the HDR error is the read-back radiance's"))
add_knob(Knob("hdr_format_bright", ("rgba32float", "rgba16float"), "rgba32float",
              lambda v: ({"hdr_format": v, "env_intensity": BRIGHT}, {"intensity": S.IMAGE_INTENSITY * BRIGHT}),
              note=f"lights and sky x {BRIGHT:g} at EV 0: rgba16float clamps the HDR image at 65000"))


def timing_row(res) -> dict:
    return {"gpu_median_ms": p(res, "gpu_total_ms", "median"), "gpu_p5_ms": p(res, "gpu_total_ms", "p5"),
            "gpu_p95_ms": p(res, "gpu_total_ms", "p95"), "frames_timed": res.get("frames_timed"),
            "cpu_median_ms": p(res, "cpu_encode_ms", "median"), "first_frame_s": res.get("first_frame_s"),
            "peak_bytes": p(res, "memory", "peak_bytes"),
            "gpu_pass_ms": {k: v.get("median") for k, v in res.get("gpu_pass_ms", {}).items()}}


def reference_for(opts, knob: Knob, lights: int, assets, cache: dict) -> dict:
    """The knob's converged reference; knobs whose reference is the same configuration share one."""
    settings, scene_kw = knob.config(knob.reference)
    key = (repr(sorted({**settings, "render_scale": 1.0}.items())), repr(sorted(scene_kw.items())), knob.spp)
    if key not in cache:
        say(opts, f"  knob {knob.name}: {knob.spp}-spp reference at {knob.reference}")
        try:
            cache[key] = render_supersampled(opts.size, lambda: S.scene_a(lights, assets, **scene_kw), settings,
                                             knob.spp)
        except Exception as exc:  # noqa: BLE001 - a broken reference must not end the run
            cache[key] = {"error": f"{type(exc).__name__}: {exc}"}
    return cache[key]


def run_knob(opts, knob: Knob, lights: int, assets, cache=None) -> dict:
    truth = reference_for(opts, knob, lights, assets, {} if cache is None else cache)
    rows = []
    for value in knob.values:
        settings, scene_kw = knob.config(value)
        res = run_config(opts, f"knob {knob.name}={value}", lambda kw=scene_kw: S.scene_a(lights, assets, **kw),
                         settings, want_hdr=True, capture=True, frames=max(opts.frames, MIN_TIMED_FRAMES),
                         min_frames=MIN_TIMED_FRAMES)
        images = res.pop("_images", None)
        row = {"value": value, "reference": value == knob.reference, "settings": settings, **timing_row(res)}
        if "error" in res:
            row["error"] = res["error"]
        elif "error" not in truth and images is not None:
            row["errors"] = image_errors((truth["hdr"], truth["ldr"]), images, opts.size)
        rows.append(row)
    out = {"reference": knob.reference, "reference_spp": knob.spp, "lights": lights, "note": knob.note, "rows": rows,
           "reference_residual": truth.get("residual"), "reference_error": truth.get("error")}
    if knob.name == "default" and rows and rows[0].get("errors"):
        db = rows[0]["errors"]["ldr_psnr_db"]
        out["target_db"] = DEFAULT_TARGET_DB
        out["meets_target"] = db is None or db >= DEFAULT_TARGET_DB
    return out


def run_knobs(opts, assets, knobs=None) -> dict:
    lights = opts.lights[0] if opts.lights else 192
    cache = {}
    return {name: run_knob(opts, k, lights, assets, cache) for name, k in KNOBS.items() if not knobs or name in knobs}
