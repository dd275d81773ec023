"""The compute rasterizer: visibility (depth + ids) or depth alone, rasterized in compute shaders.

``layout`` declares its GPU structs and bind groups, ``batches`` numbers the (instance, triangle)
elements of a set of batches, ``rasterizer`` records the dispatches. The graph passes that use it
are ``passes/compute_raster.py`` (geometry "compute") and, later, shadow passes (``depth`` entry).
See docs/rendering.md, "Compute rasterizer".
"""

from .batches import RasterBatches
from .layout import raster_mode
from .rasterizer import ComputeRasterizer, RasterTargets

__all__ = ["ComputeRasterizer", "RasterBatches", "RasterTargets", "raster_mode"]
