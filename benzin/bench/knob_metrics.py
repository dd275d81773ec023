"""Image error of a knob row against its reference: HDR PSNR with a p99 peak, 8-bit PSNR and counts.

The HDR peak is the reference's 99th percentile (over pixels and channels), not its maximum: a few
emissive markers or a sun reflection would otherwise set the peak and hide every other error.
"""

from __future__ import annotations

import numpy as np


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
    """``ref``/``img``: (linear HDR, display image) pairs; the display images may be float (a reference's
    mean of 8-bit samples) or 8-bit. Lower-resolution HDR is upsampled bilinearly to ``size``."""
    (rh, rl), (ih, il) = ref, img
    rh = np.nan_to_num(upsample_bilinear(rh[..., :3].astype(np.float64), size), nan=0.0, posinf=6.5e4)
    ih = np.nan_to_num(upsample_bilinear(ih[..., :3].astype(np.float64), size), nan=0.0, posinf=6.5e4)
    peak = float(max(np.percentile(rh, 99), 1e-6))
    rl8, il8 = rl[..., :3].astype(np.float64), il[..., :3].astype(np.float64)
    diff8 = np.abs(rl8 - il8)
    return {
        "hdr_psnr_db": psnr(rh, ih, peak), "hdr_peak_p99": round(peak, 4),
        "hdr_max_abs": round(float(np.abs(rh - ih).max()), 5), "hdr_mean_abs": round(float(np.abs(rh - ih).mean()), 6),
        "ldr_psnr_db": psnr(rl8, il8, 255.0), "ldr_max_abs": round(float(diff8.max()), 2),
        "ldr_mean_abs": round(float(diff8.mean()), 4),
        "ldr_pixels_differing": round(float(np.mean(np.any(diff8 >= 1.0, axis=-1))), 5),
    }
