"""Ground truth for the knobs bench: the scene at a setting, supersampled with 64 jittered samples per pixel.

``render_supersampled`` draws the frame ``spp`` times (a square grid of sub-pixel offsets, applied as a
projection shift: the same camera, other sample positions) at render scale 1 and averages the linear
HDR and the display image (the box filter of the displayed samples, in float). Its own residual is the
error of the first quarter-density grid (every other offset in x and y) against the whole: an upper
bound on how far the reference is from converged. Reused by every knob row, the AA rows included.
"""

from __future__ import annotations

import math

import numpy as np

from .knob_metrics import image_errors
from .runner import make_renderer, new_device


class JitteredCamera:
    """``camera`` with its projection shifted by ``(dx, dy)`` pixels of a ``size`` viewport."""

    def __init__(self, camera, dx: float, dy: float, size):
        self.camera, self.dx, self.dy, self.size = camera, dx, dy, size
        self.znear = getattr(camera, "znear", 0.0)

    @property
    def view_from_world(self):
        return self.camera.view_from_world

    def projection(self, aspect=None):
        proj = getattr(self.camera, "projection", None)
        m = np.array(proj(aspect) if proj else self.camera.clip_from_view, np.float64)
        w, h = self.size
        if m[3, 3] == 0.0:  # perspective: x_ndc = (m00 x + m02 z) / -z, so m02 shifts it
            m[0, 2] -= 2.0 * self.dx / w
            m[1, 2] += 2.0 * self.dy / h
        else:  # orthographic: the translation column
            m[0, 3] += 2.0 * self.dx / w
            m[1, 3] -= 2.0 * self.dy / h
        return m

    @property
    def clip_from_view(self):
        return self.projection(self.size[0] / self.size[1])

    def __getattr__(self, name):  # everything else (position, forward, ...) is the camera's
        return getattr(self.camera, name)


def offsets(spp: int) -> list:
    """A k x k grid of sub-pixel offsets (pixels, in (-0.5, 0.5)), k = sqrt(spp), row-major."""
    k = int(round(math.sqrt(spp)))
    if k * k != spp:
        raise ValueError(f"spp must be a square, got {spp}")
    g = (np.arange(k) + 0.5) / k - 0.5
    return [(float(x), float(y)) for y in g for x in g]


def render_supersampled(size, build, settings: dict, spp: int = 64) -> dict:
    """{"hdr", "ldr" (float), "residual" (errors of the quarter grid against the whole), "spp"}."""
    spec = build()
    settings = {**settings, "render_scale": 1.0}
    r = make_renderer(new_device(), size, **settings)
    k = int(round(math.sqrt(spp)))
    hdr = ldr = None
    sub_hdr = sub_ldr = None
    n_sub = 0
    for i, (dx, dy) in enumerate(offsets(spp)):
        out = r.render(spec.world, JitteredCamera(spec.camera, dx, dy, size), want_hdr=True)
        h, l8 = r.read_hdr()[..., :3].astype(np.float64), out.read()[..., :3].astype(np.float64)
        hdr = h if hdr is None else hdr + h
        ldr = l8 if ldr is None else ldr + l8
        if (i % k) % 2 == 0 and (i // k) % 2 == 0:
            sub_hdr = h if sub_hdr is None else sub_hdr + h
            sub_ldr = l8 if sub_ldr is None else sub_ldr + l8
            n_sub += 1
    r.close()
    hdr, ldr = hdr / spp, ldr / spp
    residual = image_errors((hdr, ldr), (sub_hdr / n_sub, sub_ldr / n_sub), size) if n_sub < spp else None
    return {"hdr": hdr, "ldr": ldr, "residual": residual, "spp": spp, "residual_spp": n_sub}
