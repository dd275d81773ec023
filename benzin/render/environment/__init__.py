"""Environment lighting: HDR files -> radiance cube, GGX-prefiltered specular cube and SH irradiance.

``hdr`` (equirect loading, RGBE), ``prepare`` (a source streamed into a bounded image and its SH),
``sh`` (L2 spherical harmonics in float64), ``maps``
(EnvironmentMaps: the GPU build), ``cache`` (one EnvironmentMaps per source, oldest evicted),
``readback`` (cube -> numpy by sampling). The sky that shows the cube is a pass: passes/sky.py.
See docs/environment.md.
"""

from .cache import EnvironmentCache
from .prepare import load_equirect
from .maps import EnvironmentMaps

__all__ = ["EnvironmentCache", "EnvironmentMaps", "load_equirect"]
