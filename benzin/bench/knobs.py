"""Error against run time: every knob that trades quality for speed, against its highest-quality value.

Each knob is varied alone on scene A (192 lights at the default scene's 0.35 cd so the image is not
washed out; other knobs at their defaults). Errors are measured on the last frame (static camera):
linear HDR (``renderer.read_hdr()``; for ``render_scale`` < 1 the lower-resolution HDR is upsampled
bilinearly in numpy to the output size) and the 8-bit output (always at the output size).
"""

from __future__ import annotations

import numpy as np

from . import scenes as S
from .runner import run_config
from .timing import p

# knob -> (values, highest-quality value, settings for a value, scene kwargs for a value)
KNOBS = {
    "render_scale": ((1.0, 0.75, 0.5), 1.0),
    "normal_encoding": (("xyz16f", "oct16f", "oct8"), "xyz16f"),
    "light_cutoff": ((0.0, 0.01, 0.05, 0.2), 0.0),  # on lights with NO range
    "light_range": (("none", 4.0), "none"),  # range 4 vs unranged (cutoff 0)
    "cube_size": ((512, 256, 128, 64), 512),
    "geometry": (("raster", "visibility"), "raster"),  # G-buffer from fragment shading vs compute resolve
}


def upsample_bilinear(img: np.ndarray, size) -> np.ndarray:
    """(h, w, c) -> (H, W, c), pixel centres aligned (as a GPU's linear sampler with clamp)."""
    h, w = img.shape[:2]
    W, H = size
    if (w, h) == (W, H):
        return img
    ys = np.clip((np.arange(H) + 0.5) * h / H - 0.5, 0, h - 1)
    xs = np.clip((np.arange(W) + 0.5) * w / W - 0.5, 0, w - 1)
    y0, x0 = np.floor(ys).astype(int), np.floor(xs).astype(int)
    y1, x1 = np.minimum(y0 + 1, h - 1), np.minimum(x0 + 1, w - 1)
    fy, fx = (ys - y0)[:, None, None], (xs - x0)[None, :, None]
    a = img[y0][:, x0] * (1 - fx) + img[y0][:, x1] * fx
    b = img[y1][:, x0] * (1 - fx) + img[y1][:, x1] * fx
    return a * (1 - fy) + b * fy


def psnr(ref: np.ndarray, img: np.ndarray, peak: float) -> float | None:
    mse = float(np.mean((ref.astype(np.float64) - img.astype(np.float64)) ** 2))
    if mse == 0:
        return None  # identical: infinite PSNR (JSON null, "inf" in the table)
    return round(10.0 * np.log10(peak * peak / mse), 3)


def image_errors(ref, img, size) -> dict:
    (rh, rl), (ih, il) = ref, img
    rh = np.nan_to_num(rh[..., :3].astype(np.float64), nan=0.0, posinf=6.5e4)
    ih = np.nan_to_num(upsample_bilinear(ih[..., :3].astype(np.float64), size), nan=0.0, posinf=6.5e4)
    if rh.shape != ih.shape:
        rh = upsample_bilinear(rh, size)
    peak = float(max(rh.max(), 1e-6))
    rl8, il8 = rl[..., :3].astype(np.int32), il[..., :3].astype(np.int32)
    return {
        "hdr_psnr_db": psnr(rh, ih, peak), "hdr_peak": round(peak, 4),
        "hdr_max_abs": round(float(np.abs(rh - ih).max()), 5), "hdr_mean_abs": round(float(np.abs(rh - ih).mean()), 6),
        "ldr_psnr_db": psnr(rl8, il8, 255.0), "ldr_max_abs": int(np.abs(rl8 - il8).max()),
        "ldr_mean_abs": round(float(np.abs(rl8 - il8).mean()), 4),
        "ldr_pixels_differing": round(float(np.mean(np.any(rl8 != il8, axis=-1))), 5),
    }


def _config(knob, value):
    """(settings, scene builder kwargs) for one knob value."""
    settings, scene = {}, {"intensity": S.IMAGE_INTENSITY, "range_": S.THESIS_RANGE}
    if knob == "light_cutoff":
        settings["light_cutoff"] = float(value)
        scene["range_"] = 0.0
    elif knob == "light_range":
        scene["range_"] = 0.0 if value == "none" else float(value)
    else:
        settings[knob] = value
    if knob == "normal_encoding":
        # the encodings are the raster G-buffer's (the visibility path stores rgba16float)
        settings["geometry"] = "raster"
    return settings, scene


def run_knobs(opts, assets, knobs=None) -> dict:
    lights = opts.lights[0] if opts.lights else 192
    out = {}
    for knob, (values, best) in KNOBS.items():
        if knobs and knob not in knobs:
            continue
        rows, ref_images = [], None
        for value in sorted(values, key=lambda v: v != best):  # the reference first
            settings, scene_kw = _config(knob, value)
            res = run_config(opts, f"knob {knob}={value}", lambda kw=scene_kw: S.scene_a(lights, assets, **kw),
                             settings, want_hdr=True, capture=True)
            images = res.pop("_images", None)
            row = {"value": value, "reference": value == best, "settings": settings,
                   "gpu_median_ms": p(res, "gpu_total_ms", "median"), "gpu_p95_ms": p(res, "gpu_total_ms", "p95"),
                   "cpu_median_ms": p(res, "cpu_encode_ms", "median"), "first_frame_s": res.get("first_frame_s"),
                   "peak_bytes": p(res, "memory", "peak_bytes"),
                   "gpu_pass_ms": {k: v.get("median") for k, v in res.get("gpu_pass_ms", {}).items()}}
            if "error" in res:
                row["error"] = res["error"]
            elif value == best:
                ref_images = images
                row["errors"] = image_errors(images, images, opts.size)
            elif ref_images is not None and images is not None:
                row["errors"] = image_errors(ref_images, images, opts.size)
            rows.append(row)
        out[knob] = {"reference": best, "lights": lights, "rows": rows}
    return out
