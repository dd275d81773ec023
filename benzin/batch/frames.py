"""The batch's one seam with the renderer: make a renderer, render views, hand back numpy arrays.

Everything the batch needs from ``benzin.render`` for pixels goes through here, so when the renderer
grows G-buffer read-backs (depth, normal, albedo, ids, alpha) and an asynchronous read-back ring,
only this module changes. The contract of ``render_views`` (dtypes and shapes per output name) is
written in ``outputs.py``.

Today the renderer gives the tonemapped colour (``Renderer.render(...).read()``) and the linear HDR
buffer (``want_hdr=True`` + ``read_hdr()``); every other output raises a ConfigError listing these.
Read-back is synchronous per view (the ring will overlap frame k's copy with frame k+1's draw).

Supersampling (``antialias`` ssaa4 / ssaa16): the renderer draws at s x s the size and each output
is box-filtered here, colour in linear light after the tonemap (as a hardware resolve of an sRGB
target does), HDR before it. Non-colour outputs will take the centre sample (never averaged ids).
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ..errors import ConfigError
from .outputs import OUTPUT_NAMES

AVAILABLE = ("color", "hdr")  # what the renderer can deliver today


def check_outputs(names) -> None:
    """Refuse, before anything is rendered, outputs the renderer cannot deliver yet."""
    missing = [n for n in names if n not in AVAILABLE]
    unknown = [n for n in missing if n not in OUTPUT_NAMES]
    if unknown:
        raise ConfigError(f"unknown outputs {unknown}; known: {', '.join(OUTPUT_NAMES)}")
    if missing:
        raise ConfigError(f"outputs {', '.join(missing)} are not available from the renderer yet; "
                          f"available now: {', '.join(AVAILABLE)}")


def make_renderer(size, settings, supersampling: int = 1, device=None):
    from ..render.renderer import Renderer

    return Renderer(device, (size[0] * supersampling, size[1] * supersampling), settings, timers=False)


def set_settings(renderer, settings) -> None:
    """Switch the look (tonemap, exposure, ...) between lighting variations; the plan follows."""
    renderer.settings = settings.validated()


def _box(a: np.ndarray, s: int) -> np.ndarray:
    h, w = a.shape[0] // s, a.shape[1] // s
    return a.reshape(h, s, w, s, *a.shape[2:]).mean(axis=(1, 3))


def _color(renderer, texture, hdr, bits: int, s: int) -> np.ndarray:
    from ..color import linear_to_srgb, srgb_to_linear
    from ..render.api.tonemap_cpu import tonemap_to_srgb16

    if bits == 16:  # tonemapped on the CPU from the float buffer, so the extra bits are real
        srgb = tonemap_to_srgb16(hdr, renderer.settings).astype(np.float64) / 65535.0
    elif s == 1:
        return texture.read()[..., :3]
    else:
        srgb = texture.read()[..., :3].astype(np.float64) / 255.0
    if s > 1:
        srgb = linear_to_srgb(_box(srgb_to_linear(srgb), s))
    top = 65535.0 if bits == 16 else 255.0
    return np.round(srgb * top).astype(np.uint16 if bits == 16 else np.uint8)


def render_views(renderer, world, cameras, outputs, color_bits: int = 8, supersampling: int = 1) -> Iterator[dict]:
    """Render ``world`` from each camera; yield ``{output name: ndarray}`` per view, in order.

    ``outputs``: names from outputs.OUTPUT_NAMES (ConfigError for ones not available yet);
    ``color_bits``: 8 or 16 for the colour output; ``supersampling``: the factor the renderer was
    made with (``make_renderer``).
    """
    names = tuple(outputs)
    check_outputs(names)
    want_hdr = "hdr" in names or color_bits == 16
    for camera in cameras:
        texture = renderer.render(world, camera, want_hdr=want_hdr)
        hdr = renderer.read_hdr()[..., :3] if want_hdr else None
        arrays = {}
        if "color" in names:
            arrays["color"] = _color(renderer, texture, hdr, color_bits, supersampling)
        if "hdr" in names:
            arrays["hdr"] = (_box(hdr.astype(np.float64), supersampling).astype(np.float32) if supersampling > 1
                             else np.ascontiguousarray(hdr, dtype=np.float32))
        yield arrays
