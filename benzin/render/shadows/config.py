"""The shadow knobs (``RenderSettings.shadow``) and which lights cast (``RenderSettings.shadows``).

Every knob trades quality for GPU time; ``benzin bench --scene knobs`` measures each one against a
ray-traced reference (docs/shadows.md, docs/benchmarks.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...errors import ConfigError

# RenderSettings.shadows: "all" = the sun and every local light that asks (``shadow=True``) plus the
# ``important_lights`` that matter most for the view; "sun" = the sun only; "none" = nothing casts.
SHADOW_MODES = ("all", "sun", "none")
FILTERS = ("pcf", "pcss")  # PCF of fixed radius, or percentage-closer soft shadows (contact hardening)
MAX_CASCADES = 4  # ShadowInfo.splits is a vec4


def _pow2(v) -> bool:
    return isinstance(v, int) and v > 0 and v & (v - 1) == 0


@dataclass
class ShadowSettings:
    cascades: int = 4  # sun cascades (1..4); fewer are used when the scene is small (fitted to its bounds)
    resolution: int = 1024  # texels per side of one sun cascade (raster cost: see docs/shadows.md)
    filter: str = "pcf"
    taps: int = 16  # PCF taps (a Vogel disc, rotated per pixel); 1 = one bilinear 2x2 comparison
    radius: float = 1.5  # PCF radius in texels (PCSS: the smallest radius)
    bias: float = 0.5  # constant depth bias in texels (0.5: least error in the bias rows of docs/shadows.md)
    slope_bias: float = 0.5  # depth bias in texels x tan(angle between normal and light)
    normal_bias: float = 0.5  # receiver offset along its normal in texels x sin(angle)
    atlas: int = 4096  # side of the atlas holding the local lights' tiles (and the cascades with them)
    max_lights: int = 16  # local lights with shadows at most (the least important lose theirs)
    important_lights: int = 0  # also shadow the N local lights that matter most for the view
    distance: float = 0.0  # sun shadows end this far from the camera (metres); 0: where the scene ends
    split_lambda: float = 0.75  # cascade splits: 0 uniform, 1 logarithmic (practical split scheme)
    sun_angle: float = 0.53  # PCSS: the sun's angular diameter in degrees (the real sun's by default)
    light_radius: float = 0.05  # PCSS: radius of spot and point lights in metres (KHR lights are points)

    def validated(self) -> ShadowSettings:
        where = "RenderSettings.shadow"
        if self.filter not in FILTERS:
            raise ConfigError(f"{where}.filter {self.filter!r}: choose one of {', '.join(FILTERS)}")
        if not isinstance(self.cascades, int) or not 1 <= self.cascades <= MAX_CASCADES:
            raise ConfigError(f"{where}.cascades {self.cascades!r} must be an integer 1..{MAX_CASCADES}")
        for name, lo, hi in (("resolution", 64, 8192), ("atlas", 256, 16384)):
            v = getattr(self, name)
            if not _pow2(v) or not lo <= v <= hi:
                raise ConfigError(f"{where}.{name} {v!r} must be a power of two in {lo}..{hi}")
        if not isinstance(self.taps, int) or not 1 <= self.taps <= 64:
            raise ConfigError(f"{where}.taps {self.taps!r} must be an integer 1..64")
        for name in ("max_lights", "important_lights"):
            v = getattr(self, name)
            if not isinstance(v, int) or not 0 <= v <= 256:
                raise ConfigError(f"{where}.{name} {v!r} must be an integer 0..256")
        for name in ("radius", "bias", "slope_bias", "normal_bias", "distance", "sun_angle", "light_radius"):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ConfigError(f"{where}.{name} {v!r} must be a finite number >= 0")
        if not 0.0 <= self.split_lambda <= 1.0:
            raise ConfigError(f"{where}.split_lambda {self.split_lambda!r} must be in 0..1")
        if self.radius > 32 or self.sun_angle > 20:
            raise ConfigError(f"{where}: radius <= 32 texels and sun_angle <= 20 degrees")
        return self
