"""Anti-aliasing: error against run time for each ``antialias`` mode, against a 64-samples-per-pixel reference.

The reference is ground truth for the pixel's box integral, not our best mode: the knob scene (antialias
"none") drawn at ``render_scale`` 4 (4 x 4 samples per pixel, so textures are read at the mip level of
that footprint, as ssaa16 reads them: a reference of 1x renders would keep the coarser 1x mips and count
the sharper textures of supersampling as error) in 2 x 2 renders with the camera jittered by a quarter of
an internal pixel (``Renderer.jitter``): together a regular 8 x 8 grid, 64 samples per pixel, averaged in
float64 linear HDR. Its 8-bit counterpart is that mean tonemapped and sRGB-encoded on the CPU
(``api/tonemap_cpu``), unquantised: the reference resolves in linear HDR, as the SSAA modes do. A second
reference passes the same 64 samples through the SSAA resolve's filter (Blackman-Harris, radius 1 pixel,
``FilteredAccumulator``): the error against it is the sampling error alone, without the filter's blur.

Per mode: GPU ms (median, p95) from the knob suite's timing, and on the last frame PSNR of the HDR (peak
= the reference's max) and of the 8-bit image, over all pixels and over the *edge pixels*: those whose 64
samples span more than ``EDGE_SPREAD`` in 8-bit luma (geometric edges, and texture detail finer than a
pixel: where a single sample aliases). FXAA works after the tonemap, so its HDR equals "none"'s.
"""

from __future__ import annotations

import numpy as np

from . import scenes as S
from .knobs import psnr
from .runner import new_device, run_config, say
from .timing import p

MODES = ("none", "fxaa", "ssaa4", "ssaa16")
REFERENCE_SCALE, REFERENCE_JITTER = 4, 2  # 4x4 supersampled renders x 2x2 jitters = 8 x 8 = 64 samples per pixel
EDGE_SPREAD = 8  # 8-bit luma range over the 64 samples above which a pixel is an edge pixel


def blackman_harris(d, radius: float) -> np.ndarray:
    """The resolve's window (wgsl/aa_resolve.wgsl), 0 outside the radius."""
    t = np.clip(0.5 + 0.5 * np.asarray(d, np.float64) / radius, 0.0, 1.0)
    w = 0.35875 - 0.48829 * np.cos(2 * np.pi * t) + 0.14128 * np.cos(4 * np.pi * t) - 0.01168 * np.cos(6 * np.pi * t)
    return w * (np.abs(d) < radius)


def _add_shifted(out, img, w: float, dx: int, dy: int):
    """out[y, x] += w * img[y - dy, x - dx] where both exist (in place: no full-size temporaries)."""
    h, wd = img.shape[:2]
    out[max(dy, 0):h + min(dy, 0), max(dx, 0):wd + min(dx, 0)] += w * img[max(-dy, 0):h - max(dy, 0),
                                                                          max(-dx, 0):wd - max(dx, 0)]


class FilteredAccumulator:
    """Sum of jittered renders through the resolve's filter: a sample at pixel (x, y) + jitter lands at
    distance (x - x' + jx, y - y' + jy) from output pixel (x', y'); with radius 1 and |jitter| < 1/2
    only the 3 x 3 neighbours receive it. Weights are normalised per pixel (the image border too)."""

    def __init__(self, radius: float):
        self.radius, self.sum, self.weight = radius, None, None

    def add(self, img, jx: float, jy: float):
        """``img``: a render whose samples lie (jx, jy) pixels from the pixel centres (x right, y down)."""
        if self.sum is None:
            self.sum, self.weight = np.zeros_like(img), np.zeros(img.shape[:2] + (1,))
        ones = np.ones(img.shape[:2] + (1,))
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                # out pixel x' gets the sample of pixel x' - dx, at distance jx - dx from its centre
                w = float(blackman_harris(jx - dx, self.radius) * blackman_harris(jy - dy, self.radius))
                if w > 0:
                    _add_shifted(self.sum, img, w, dx, dy)
                    _add_shifted(self.weight, ones, w, dx, dy)

    def value(self):
        return self.sum / np.maximum(self.weight, 1e-30)


def reference_images(opts, build, settings, scale: int = REFERENCE_SCALE, jitter: int = REFERENCE_JITTER) -> dict:
    """Box mean, Blackman-Harris mean, 8-bit counterparts and the edge mask of ``(scale * jitter)^2`` samples
    per pixel: ``jitter`` x ``jitter`` renders at ``render_scale`` = ``scale``, each jittered by a fraction of
    an internal pixel, so together their samples fill the regular grid of ``scale * jitter`` per side."""
    from ..color import linear_to_srgb
    from ..render.api.tonemap_cpu import tonemap
    from ..render.passes.antialias import RESOLVE_RADIUS
    from .runner import make_renderer

    n = scale * jitter  # samples per pixel side
    dev = new_device()
    spec = build()
    r = make_renderer(dev, opts.size, **settings, antialias="none", render_scale=float(scale))
    s = r.settings
    w, h = opts.size
    total, lo, hi = np.zeros((h, w, 3)), np.full((h, w), np.inf), np.full((h, w), -np.inf)
    filtered = FilteredAccumulator(RESOLVE_RADIUS)
    # sub-grid k of a pixel is at (k + 1/2) / n - 1/2 pixels from its centre; the render's sample of internal
    # pixel i sits at its centre minus the jitter (internal pixels), i.e. sub-grid k = i * jitter + kj
    for kjy in range(jitter):
        for kjx in range(jitter):
            r.jitter = (0.5 - (kjx + 0.5) / jitter, 0.5 - (kjy + 0.5) / jitter)
            r.render(spec.world, spec.camera, want_hdr=True)
            big = r.read_hdr()[..., :3].astype(np.float64)  # (h * scale, w * scale)
            luma = linear_to_srgb(tonemap(big, s.exposure, s.tonemap)) @ np.array([0.2126, 0.7152, 0.0722]) * 255
            luma = luma.reshape(h, scale, w, scale)
            lo, hi = np.minimum(lo, luma.min(axis=(1, 3))), np.maximum(hi, luma.max(axis=(1, 3)))
            total += big.reshape(h, scale, w, scale, 3).sum(axis=(1, 3))
            for ky in range(scale):
                for kx in range(scale):
                    gx, gy = kx * jitter + kjx, ky * jitter + kjy
                    filtered.add(big[ky::scale, kx::scale], (gx + 0.5) / n - 0.5, (gy + 0.5) / n - 0.5)
    r.close()
    hdr = total / (n * n)
    bh = filtered.value()
    return {"hdr": hdr, "ldr": linear_to_srgb(tonemap(hdr, s.exposure, s.tonemap)) * 255.0,
            "edges": (hi - lo) > EDGE_SPREAD, "samples": n * n,
            "hdr_bh": bh, "ldr_bh": linear_to_srgb(tonemap(bh, s.exposure, s.tonemap)) * 255.0}


def aa_errors(ref: dict, hdr, ldr) -> dict:
    """PSNR (all pixels, edge pixels) of HDR and 8-bit, and the edge pixels' mean abs 8-bit error."""
    rh, ih = ref["hdr"], np.nan_to_num(hdr[..., :3].astype(np.float64), nan=0.0, posinf=6.5e4)
    rl, il = ref["ldr"], ldr[..., :3].astype(np.float64)
    edges = ref["edges"]
    peak = float(max(rh.max(), 1e-6))
    out = {"hdr_psnr_db": psnr(rh, ih, peak), "ldr_psnr_db": psnr(rl, il, 255.0),
           "ldr_psnr_bh_db": psnr(ref["ldr_bh"], il, 255.0), "hdr_psnr_bh_db": psnr(ref["hdr_bh"], ih, peak),
           "edge_pixels": int(edges.sum()), "edge_share": round(float(edges.mean()), 5)}
    if edges.any():
        out.update({"edge_hdr_psnr_db": psnr(rh[edges], ih[edges], peak),
                    "edge_ldr_psnr_db": psnr(rl[edges], il[edges], 255.0),
                    "edge_ldr_mean_abs": round(float(np.abs(rl[edges] - il[edges]).mean()), 4)})
    return out


def run_antialias(opts, assets, lights: int) -> dict:
    """The knob suite's "antialias" entry: rows per mode, errors against the jittered reference."""
    settings = {}
    build = (lambda: S.scene_a(lights, assets, intensity=S.IMAGE_INTENSITY, range_=S.THESIS_RANGE))
    say(opts, f"  antialias reference: {REFERENCE_JITTER ** 2} jittered renders at {REFERENCE_SCALE}x{REFERENCE_SCALE}")
    try:
        ref = reference_images(opts, build, settings)
    except Exception as exc:  # noqa: BLE001  (a failed reference leaves the timings)
        say(opts, f"  antialias reference: ERROR {type(exc).__name__}: {exc}")
        ref = None
    rows = []
    for mode in MODES:
        cfg = {**settings, "antialias": mode}
        res = run_config(opts, f"knob antialias={mode}", build, cfg, want_hdr=True, capture=True)
        images = res.pop("_images", None)
        row = {"value": mode, "reference": False, "settings": cfg,
               "gpu_median_ms": p(res, "gpu_total_ms", "median"), "gpu_p95_ms": p(res, "gpu_total_ms", "p95"),
               "cpu_median_ms": p(res, "cpu_encode_ms", "median"), "first_frame_s": res.get("first_frame_s"),
               "peak_bytes": p(res, "memory", "peak_bytes"),
               "gpu_pass_ms": {k: v.get("median") for k, v in res.get("gpu_pass_ms", {}).items()}}
        if "error" in res:
            row["error"] = res["error"]
        elif ref is not None and images is not None:
            row["errors"] = aa_errors(ref, *images)
        rows.append(row)
    spp = (REFERENCE_SCALE * REFERENCE_JITTER) ** 2
    return {"reference": f"{spp} spp ({REFERENCE_SCALE}x{REFERENCE_SCALE} supersampled x {REFERENCE_JITTER}x"
                         f"{REFERENCE_JITTER} jittered), box filter in linear HDR", "lights": lights,
            "edge_spread": EDGE_SPREAD, "rows": rows}
