"""The library surface: one-call rendering, output files, the built-in scene, JSON render setups.

``render`` (render_outputs, render_to_array, render_to_png, world_from_file, auto_camera,
add_file_lights), ``compose`` (the one scene-composition path and its lighting presets), ``result``
(RenderResult), ``files`` (outputs as files), ``output`` (check_output, needs_hdr, write_output),
``options`` (the scene options the CLI and the sandbox share), ``exr`` (EXR through OpenEXR or
benzin's half-float writer), ``preview`` (outputs as pictures), ``turntable`` (spin videos),
``tonemap_cpu`` (the float64 reference tonemappers), ``default_scene``, ``setup_file``
(docs/rendering.md). Names load lazily, so the CLI can declare its options without importing the
renderer.
"""

from __future__ import annotations

from ...lazy_exports import lazy_exports

_EXPORTS = {
    "OUTPUT_TYPES": "output", "check_output": "output", "needs_hdr": "output", "write_output": "output",
    "add_file_lights": "render", "auto_camera": "render", "render_to_array": "render", "render_to_png": "render",
    "world_from_file": "render", "render_outputs": "render", "RenderResult": "result", "compose": "compose",
    "LIGHTING_PRESETS": "compose", "write_outputs": "files",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports(__name__, globals(), _EXPORTS)
