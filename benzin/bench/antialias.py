"""Anti-aliasing: error against run time for each ``antialias`` mode, against a 64-samples-per-pixel reference.

The reference is ground truth for the pixel's box integral, not our best mode: the knob scene (antialias
"none") drawn at ``render_scale`` 4 (4 x 4 samples per pixel, so textures are read at the mip level of
that footprint, as ssaa16 reads them: a reference of 1x renders would keep the coarser 1x mips and count
the sharper textures of supersampling as error) in 2 x 2 renders with the camera jittered by a quarter of
an internal pixel (``Renderer.jitter``): together a regular 8 x 8 grid, 64 samples per pixel, averaged in
float64 linear HDR. Its 8-bit counterpart is that mean tonemapped and sRGB-encoded on the CPU
(``api/tonemap_cpu``), unquantised: the reference resolves in linear HDR, as the SSAA modes do. A second
reference passes the same 64 samples through the SSAA resolve's filter (Blackman-Harris, radius 1 pixel,
``resolve_grid``): the error against it is the sampling error alone, without the filter's blur.

Per mode: GPU ms (median, p95) from the knob suite's timing, and on the last frame PSNR of the HDR (peak
= the reference's max) and of the 8-bit image, over all pixels and over the *edge pixels*: those whose 64
samples' luminance spans more than ``EDGE_SPREAD`` 8-bit steps (tonemapped as a grey, sRGB): geometric
edges, and texture detail finer than a pixel, where a single sample aliases. FXAA works after the
tonemap, so its HDR equals "none"'s.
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


def _resolve_axis(a: np.ndarray, axis: int, weights) -> np.ndarray:
    """``a`` with (pixels, n sub-samples) at (axis - 1, axis) -> the pixels, each the normalised weighted sum of
    the sub-samples of pixels -1, 0, +1 (``weights(d)``: n weights). Strided views of the big array, no copies."""
    n, m, p = a.shape[axis], a.shape[axis - 1], axis - 1
    ws = {d: np.asarray(weights(d), np.float64) for d in (-1, 0, 1)}
    ws = {d: wd for d, wd in ws.items() if wd.any()}
    sums = {d: 0.0 for d in ws}
    for k in range(n):
        sub = a[(slice(None),) * axis + (k,)].astype(np.float64)  # this sub-sample of every pixel
        for d, wd in ws.items():
            if wd[k]:
                sums[d] = sums[d] + wd[k] * sub
    out = np.zeros(sub.shape, np.float64)
    norm = np.zeros(m)
    for d, t in sums.items():  # the samples of pixel x + d, moved onto pixel x
        src = (slice(None),) * p + (slice(max(d, 0), m + min(d, 0)),)
        dst = (slice(None),) * p + (slice(max(-d, 0), m - max(d, 0)),)
        out[dst] += t[src]
        norm[dst[p]] += ws[d].sum()
    return out / norm.reshape((m,) + (1,) * (out.ndim - p - 1))


def resolve_grid(grid: np.ndarray, n: int, weights) -> np.ndarray:
    """A supersampled image (``n`` x ``n`` samples per pixel, (h n, w n, c)) resolved by a separable filter:
    ``weights(d)`` gives the n weights of the samples of the pixel ``d`` (-1, 0, 1) away, by sub-sample;
    normalised per pixel (the image border too). Columns first, so the row pass sees 1/n of the data."""
    hn, wn, c = grid.shape
    cols = _resolve_axis(grid.reshape(hn, wn // n, n, c), 2, weights)  # (h n, w, c)
    return _resolve_axis(cols.reshape(hn // n, n, wn // n, c), 1, weights)  # (h, w, c)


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
    grid = np.zeros((h * n, w * n, 3), np.float32)  # every sample, on the regular n x n grid per pixel
    # internal pixel i's sample sits at its centre minus the jitter (internal pixels): grid index i * jitter + k
    for ky in range(jitter):
        for kx in range(jitter):
            r.jitter = (0.5 - (kx + 0.5) / jitter, 0.5 - (ky + 0.5) / jitter)
            r.render(spec.world, spec.camera, want_hdr=True)
            grid[ky::jitter, kx::jitter] = r.read_hdr()[..., :3]
    r.close()
    offsets = (np.arange(n) + 0.5) / n - 0.5  # the sub-samples' positions in their pixel
    hdr = resolve_grid(grid, n, lambda d: np.full(n, float(d == 0)))  # the box: the pixel's own samples
    bh = resolve_grid(grid, n, lambda d: blackman_harris(d + offsets, RESOLVE_RADIUS))
    # edge mask: the spread of the samples' luminance, each end through the tonemap as a grey (monotonic)
    lum = (grid @ np.array([0.2126, 0.7152, 0.0722], np.float32)).reshape(h, n, w, n)
    ends = np.stack([lum.min(axis=(1, 3)), lum.max(axis=(1, 3))], -1).astype(np.float64)
    grey8 = linear_to_srgb(tonemap(np.repeat(ends[..., None], 3, -1), s.exposure, s.tonemap))[..., 0] * 255.0
    return {"hdr": hdr, "ldr": linear_to_srgb(tonemap(hdr, s.exposure, s.tonemap)) * 255.0,
            "edges": (grey8[..., 1] - grey8[..., 0]) > EDGE_SPREAD, "samples": n * n,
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
    say(opts, f"  antialias reference: {REFERENCE_JITTER ** 2} jittered renders at render_scale {REFERENCE_SCALE}")
    ref_error = None
    try:
        ref = reference_images(opts, build, settings)
    except Exception as exc:  # noqa: BLE001  (a failed reference leaves the timings)
        ref, ref_error = None, f"{type(exc).__name__}: {exc}"
        say(opts, f"  antialias reference: ERROR {ref_error}")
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
            "edge_spread": EDGE_SPREAD, "reference_error": ref_error, "rows": rows}
