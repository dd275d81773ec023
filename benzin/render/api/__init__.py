"""The library surface: one-call rendering, output files, the built-in scene, JSON render setups.

``render`` (render_to_array, render_to_png, world_from_file, auto_camera, add_file_lights),
``output`` (check_output, needs_hdr, write_output), ``exr`` (half-float EXR writer), ``tonemap_cpu``
(the float64 reference tonemappers), ``default_scene``, ``setup_file`` (docs/rendering.md).
"""

from .output import OUTPUT_TYPES, check_output, needs_hdr, write_output
from .render import add_file_lights, auto_camera, render_to_array, render_to_png, world_from_file

__all__ = ["OUTPUT_TYPES", "add_file_lights", "auto_camera", "check_output", "needs_hdr", "render_to_array",
           "render_to_png", "world_from_file", "write_output"]
