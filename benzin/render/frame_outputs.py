"""The renderer's side of the outputs: what a frame asks for, what it records, and reading it back.

``requested(outputs, settings, want_hdr)`` validates a frame's output names; ``capture`` makes the
``FrameRecord`` the frame's textures are decoded with (output_decode.py); ``read`` takes the plan
textures of the last frame back synchronously (``Texture.read``) and decodes them. An asynchronous
read-back takes the same textures (``outputs.sources``) and calls ``output_decode.decode_all``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .output_decode import FrameRecord, decode_all
from .gpu_structs import LIT_VIEWS
from .outputs import DEFAULT_OUTPUTS, LIT_OUTPUTS, OUTPUT, OUTPUT_NAMES, check_outputs, sources
from .uniforms import camera_projection


def requested(outputs, settings, want_hdr: bool) -> frozenset:
    """The frame's output names (``outputs`` None: colour), refusing what the settings cannot give."""
    names = check_outputs(DEFAULT_OUTPUTS if outputs is None else outputs)
    if want_hdr and "hdr" not in names:
        names = names + ("hdr",)
    if settings.view not in LIT_VIEWS:
        lit = [n for n in names if n in LIT_OUTPUTS - {"color"}]
        if lit:
            raise ConfigError(f"outputs {', '.join(lit)} need view 'final' (the debug view {settings.view!r} "
                              f"draws no lighting)")
    return frozenset(names)


def capture(renderer, world, camera, features) -> FrameRecord:
    """What decoding this frame needs, taken now (the scene may change before a late read-back)."""
    tables = renderer.ids.update(world, renderer.scene)
    aspect = renderer.size[0] / renderer.size[1]
    proj = camera_projection(camera, aspect)
    s = renderer.settings
    return FrameRecord(
        output_size=tuple(renderer.size), internal_size=tuple(features.size), gbuffer=features.gbuffer(),
        view_from_world=np.array(camera.view_from_world, np.float64), clip_from_view=proj,
        orthographic=bool(proj[3, 3] == 1.0 and proj[3, 2] == 0.0), tonemap=s.tonemap, exposure=s.exposure,
        transparent_background=s.transparent_background, instance_table=tables.instance_table,
        semantic_table=tables.semantic_table, instance_names=tables.instance_names,
        semantic_names=tables.semantic_names, camera=camera)  # the tables are replaced, never edited: shared


def read(renderer, names=None, color_bits: int = 8) -> dict:
    """{name: array} of the last frame's outputs (default: every output it was drawn with)."""
    rec, plan = renderer.record, renderer.plan
    if rec is None or plan is None:
        raise ConfigError("nothing rendered yet: call render() first")
    drawn = renderer.features.outputs | ({"hdr"} if renderer.features.want_hdr else set())
    names = tuple(n for n in OUTPUT_NAMES if n in drawn) if names is None else check_outputs(names)
    if color_bits not in (8, 16):
        raise ConfigError(f"color_bits must be 8 or 16, got {color_bits}")
    need = {n for n in names if n not in drawn}
    if color_bits == 16 and "color" in names and "hdr" not in drawn:
        need.add("color at 16 bits (render with want_hdr=True)")
    if need:
        raise ConfigError(f"outputs {', '.join(sorted(need))} were not rendered in the last frame "
                          f"(it has {', '.join(sorted(drawn))}); pass them to render(..., outputs=...)")
    raw = {}
    for n in names:
        for res in sources(n, rec.gbuffer, color_bits):
            if res not in raw:
                raw[res] = _output_pixels(renderer) if res == OUTPUT else plan.texture(res).read()
    return decode_all(names, raw, rec, color_bits)


def _output_pixels(renderer) -> np.ndarray:
    from ..gpu.readback import read_rgba8

    tex = renderer.output_texture
    if tex is None:
        raise ConfigError("the colour output can be read back from offscreen targets (render(target=None) or a "
                          "Texture), not from a window's swap chain")
    return read_rgba8(renderer.device, tex.wgpu)
