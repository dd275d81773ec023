"""benzin: a real-time deferred PBR renderer for Python on wgpu.

Layers depend downward only: ``benzin.render`` -> ``benzin.scene`` -> ``benzin.gpu``.
"""

from .errors import AssetError, BenzinError, ConfigError, DeviceLostError, GpuError, ShaderError

__version__ = "0.1.0"

__all__ = [
    "AssetError",
    "BenzinError",
    "ConfigError",
    "DeviceLostError",
    "GpuError",
    "ShaderError",
    "__version__",
]
