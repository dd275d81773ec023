"""The batch's one seam with the renderer: make a renderer, render views, hand back numpy arrays.

Everything the batch needs from ``benzin.render`` for pixels goes through here. The arrays are the
renderer's outputs (``Renderer.render(..., outputs=...)`` + ``Renderer.read``): names, dtypes and
shapes as declared in ``benzin/render/outputs.py``, every one of them available. Read-back is
synchronous per view (an asynchronous ring would overlap frame k's copy with frame k+1's draw; it
takes the same plan textures, ``render/outputs.sources``).

Anti-aliasing (the job's ``antialias``: none, ssaa4, ssaa16) is the renderer's own
(``RenderSettings.antialias``, docs/rendering.md "Anti-aliasing"): the frame is drawn at s x s the
size and colour, hdr and alpha are the Blackman-Harris resolve in linear HDR, before the tonemap. The
other outputs -- depth, range, normals, albedo, roughness, metallic, ids -- take one sample per output
pixel, never an average: the sample under the pixel centre, at (s // 2, s // 2) of each s x s block.
"""

from __future__ import annotations

from typing import Iterator

from ..errors import ConfigError
from ..render.outputs import OUTPUT_NAMES


def check_outputs(names) -> None:
    """Refuse, before anything is rendered, names the renderer does not know."""
    unknown = [n for n in names if n not in OUTPUT_NAMES]
    if unknown:
        raise ConfigError(f"unknown outputs {unknown}; known: {', '.join(OUTPUT_NAMES)}")


def make_renderer(size, settings, antialias: str = "none", device=None):
    from ..render.renderer import Renderer

    return Renderer(device, tuple(size), settings.copy(antialias=antialias).validated(), timers=False)


def set_settings(renderer, settings) -> None:
    """Switch the look (tonemap, exposure, ...) between lighting variations; the plan follows. The
    renderer keeps the anti-aliasing it was made with (the job's, not the render block's)."""
    renderer.settings = settings.copy(antialias=renderer.settings.antialias).validated()


def render_views(renderer, world, cameras, outputs, color_bits: int = 8) -> Iterator[dict]:
    """Render ``world`` from each camera; yield ``{output name: ndarray}`` per view, in order.

    ``outputs``: names from render/outputs.py; ``color_bits``: 8 or 16 for the colour output.
    """
    names = tuple(outputs)
    check_outputs(names)
    want_hdr = "color" in names and color_bits == 16
    for camera in cameras:
        renderer.render(world, camera, outputs=names, want_hdr=want_hdr)
        arrays = renderer.read(names, color_bits)
        yield {n: arrays[n] for n in names}
