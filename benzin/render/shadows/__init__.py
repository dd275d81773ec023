"""Shadows: sun cascades and local-light tiles in one atlas (docs/shadows.md).

``ShadowSystem`` (system.py) plans each frame's shadow views on the CPU; the shadow pass
(render/passes/shadow.py) draws them; wgsl/common_shadow.wgsl samples them in the lighting.
"""

from .config import SHADOW_MODES, ShadowSettings
from .system import ShadowFeatures, ShadowSystem

__all__ = ["SHADOW_MODES", "ShadowFeatures", "ShadowSettings", "ShadowSystem"]
