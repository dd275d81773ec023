"""Render settings: every user-visible knob, validated in one place, and the per-frame uniform."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ConfigError
from .gpu_structs import FRAME, TONEMAPS, VIEW_MODES

NORMAL_ENCODINGS = {
    # name -> (G-buffer format, defines)
    "xyz16f": ("rgba16float", {}),
    "oct16f": ("rg16float", {"NORMAL_OCT": 1}),
    "oct8": ("rg8unorm", {"NORMAL_OCT": 1, "NORMAL_UNORM": 1}),
}
LIGHTING_MODES = ("auto", "compute", "fragment")
GEOMETRY_MODES = ("auto", "raster", "visibility")


@dataclass
class Sun:
    """The one directional light (lux), glTF conventions: ``direction`` is where the light travels."""

    direction: tuple = (-0.3, -1.0, -0.4)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 0.0


@dataclass
class RenderSettings:
    exposure: float = 0.0  # EV: the HDR image is scaled by 2^exposure before the tonemapper
    tonemap: str = "neutral"
    view: str = "final"
    ambient: float = 0.03  # constant ambient (x albedo x occlusion), added to IBL when an env is present
    background: tuple = (0.0, 0.0, 0.0)  # linear HDR colour of empty pixels without an environment
    env_intensity: float = 1.0
    sun: Sun = field(default_factory=Sun)
    normal_encoding: str = "oct16f"
    lighting: str = "auto"  # compute | fragment | auto (per-adapter default, see docs/benchmarks.md)
    geometry: str = "auto"  # raster G-buffer | visibility buffer + compute resolve | auto (per adapter)
    light_cutoff: float = 0.0  # culling threshold: unranged lights stop where I/d^2 < cutoff (0 = never)
    render_scale: float = 1.0  # internal resolution factor (quality knob)
    cube_size: int = 256  # environment cubemap size (quality knob)

    def validated(self) -> RenderSettings:
        if self.tonemap not in TONEMAPS:
            raise ConfigError(f"unknown tonemapper {self.tonemap!r}; choose one of {', '.join(TONEMAPS)}")
        if self.view not in VIEW_MODES:
            raise ConfigError(f"unknown view {self.view!r}; choose one of {', '.join(VIEW_MODES)}")
        if self.normal_encoding not in NORMAL_ENCODINGS:
            raise ConfigError(f"unknown normal encoding {self.normal_encoding!r}; choose one of {', '.join(NORMAL_ENCODINGS)}")
        if self.geometry not in GEOMETRY_MODES:
            raise ConfigError(f"unknown geometry mode {self.geometry!r}; choose one of {', '.join(GEOMETRY_MODES)}")
        if self.lighting not in LIGHTING_MODES:
            raise ConfigError(f"unknown lighting mode {self.lighting!r}; choose one of {', '.join(LIGHTING_MODES)}")
        for name in ("exposure", "ambient", "env_intensity", "light_cutoff", "render_scale"):
            v = getattr(self, name)
            if not np.isfinite(v):
                raise ConfigError(f"setting {name} must be finite, got {v}")
        if not (0.05 <= self.render_scale <= 4.0):
            raise ConfigError(f"render_scale {self.render_scale} outside 0.05..4")
        if self.cube_size < 8 or self.cube_size & (self.cube_size - 1):
            raise ConfigError(f"cube_size {self.cube_size} must be a power of two >= 8")
        return self

    def copy(self, **changes) -> RenderSettings:
        return replace(self, **changes)


def _normalized(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0 and np.isfinite(n) else np.array([0.0, -1.0, 0.0])


def pack_frame(camera, size, settings: RenderSettings, light_count: int, env_mips: int = 0, frame_index: int = 0,
               env_intensity: float | None = None) -> np.ndarray:
    """The Frame uniform for one view. Inverses are taken in float64, then stored as float32."""
    w, h = size
    view = np.asarray(camera.view_from_world, dtype=np.float64)
    proj = np.asarray(camera.clip_from_view, dtype=np.float64)
    clip = proj @ view
    rot = view.copy()
    rot[:3, 3] = 0.0
    try:
        if not (np.all(np.isfinite(view)) and np.all(np.isfinite(proj))):
            raise np.linalg.LinAlgError("NaN or Inf")
        inverses = np.linalg.inv(clip), np.linalg.inv(proj), np.linalg.inv(view), np.linalg.inv(proj @ rot)
    except np.linalg.LinAlgError as exc:
        raise ConfigError(f"camera matrices are not invertible ({exc}): check the camera's position, target and lens") from None
    f = FRAME.zeros()
    f["clip_from_world"] = clip.T
    f["world_from_clip"] = inverses[0].T
    f["view_from_clip"] = inverses[1].T
    f["world_from_view"] = inverses[2].T
    f["view_from_world"] = view.T
    f["world_from_clip_rot"] = inverses[3].T
    f["camera_position"] = inverses[2][:3, 3]
    f["exposure"] = 2.0 ** settings.exposure
    f["viewport"] = (w, h, 1.0 / w, 1.0 / h)
    sun = settings.sun
    f["sun_direction"] = _normalized(sun.direction)
    f["sun_intensity"] = max(float(sun.intensity), 0.0)
    f["sun_color"] = sun.color
    f["ambient"] = settings.ambient
    f["background"] = settings.background
    f["light_count"] = light_count
    f["env_intensity"] = settings.env_intensity if env_intensity is None else env_intensity
    f["env_mips"] = env_mips
    f["view_mode"] = VIEW_MODES.index(settings.view)
    f["tonemap"] = TONEMAPS.index(settings.tonemap)
    f["light_cutoff"] = settings.light_cutoff
    f["near"] = getattr(camera, "znear", 0.0)
    f["frame_index"] = frame_index
    return f
