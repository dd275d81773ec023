"""Render settings: every user-visible knob and its choices, validated in one place.

The CLI, the sandbox UI and the benchmarks take their choice lists from here (``CHOICES``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ConfigError
from ..gpu.descriptors import MIP_FILTERS as DESCRIPTOR_MIP_FILTERS
from ..scene import limits
from .bindings import NORMAL_ENCODINGS as _NORMAL_ENCODING_FORMATS
from .environment.dfg import DFG_MODES
from .environment.prefilter import MAX_SAMPLES
from .gpu_structs import TONEMAPS, VIEW_MODES
from .hdr_format import DEFAULT_HDR_FORMAT, HDR_FORMATS
from .shadows.config import SHADOW_MODES, ShadowSettings

NORMAL_ENCODINGS = tuple(_NORMAL_ENCODING_FORMATS)  # the G-buffer contract says what each one stores
LIGHTING_MODES = ("auto", "compute", "fragment")
GEOMETRY_MODES = ("auto", "raster", "visibility", "compute", "forward")
MIP_FILTERS = ("auto", *DESCRIPTOR_MIP_FILTERS)  # the descriptor pools' modes (gpu/descriptors.py)
TEXTURE_PINS = ("auto", "on", "off")
VERTEX_FETCH = ("auto", "attributes", "pulling")
# Anti-aliasing (docs/rendering.md "Anti-aliasing"): supersampling factor per side of each SSAA mode; "fxaa" is the
# post filter on the tonemapped image. Names as the batch job's "antialias" key.
SSAA_FACTORS = {"ssaa4": 2, "ssaa16": 4}
ANTIALIAS_MODES = ("none", "fxaa") + tuple(SSAA_FACTORS)
LIGHT_LOOPS = ("auto", "compacted", "direct", "window")  # how a pixel walks its lights (render/clusters.py)
# setting name -> its allowed values (what --tonemap, --view... of the CLI offer)
CHOICES = {"tonemap": TONEMAPS, "view": VIEW_MODES, "normal_encoding": NORMAL_ENCODINGS, "lighting": LIGHTING_MODES,
           "geometry": GEOMETRY_MODES, "antialias": ANTIALIAS_MODES, "mip_filter": MIP_FILTERS,
           "texture_pins": TEXTURE_PINS, "vertex_fetch": VERTEX_FETCH, "light_loop": LIGHT_LOOPS,
           "shadows": SHADOW_MODES, "dfg": DFG_MODES, "hdr_format": HDR_FORMATS}


@dataclass
class Sun:
    """The one directional light (lux), glTF conventions: ``direction`` is where the light travels."""

    direction: tuple = (-0.3, -1.0, -0.4)
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 0.0
    shadow: bool = True  # casts cascaded shadows when it shines (and ``RenderSettings.shadows`` allows)


@dataclass
class RenderSettings:
    exposure: float = 0.0  # EV: radiance x 2^exposure is what the HDR target holds (pre-exposed)
    tonemap: str = "neutral"
    view: str = "final"
    ambient: float = 0.03  # constant ambient (x albedo x occlusion), added to IBL when an env is present
    background: tuple = (0.0, 0.0, 0.0)  # linear HDR colour of empty pixels without an environment
    env_intensity: float = 1.0
    sun: Sun = field(default_factory=Sun)
    normal_encoding: str = "oct16f"
    lighting: str = "auto"  # compute | fragment | auto (per-adapter default, see docs/benchmarks.md)
    geometry: str = "auto"  # raster G-buffer | visibility (hardware ids + resolve) | compute (ids rasterized in
    #                         compute + resolve) | forward (opaque shaded in one pass, no G-buffer; views and
    #                         outputs that read a G-buffer fall back to raster: forward_mode.py) | auto (per adapter)
    mip_filter: str = "auto"  # material textures: linear (trilinear) | nearest (mip) | point (minified) | auto
    texture_pins: str = "auto"  # core material samples compiled against their one pool: on | off | auto (per adapter)
    vertex_fetch: str = "auto"  # raster passes' vertices: attributes (vertex buffers) | pulling | auto (per adapter)
    light_cutoff: float = 0.0  # culling threshold: unranged lights stop where I/d^2 < cutoff (0 = never)
    light_loop: str = "auto"  # compacted (collect hits, then shade) | direct | window (<= 256 lights) | auto
    render_scale: float = 1.0  # internal resolution factor (quality knob)
    antialias: str = "none"  # none | fxaa (post filter on the tonemapped image) | ssaa4 / ssaa16 (2x2 / 4x4 samples)
    cube_size: int = 256  # environment cubemap size (quality knob)
    prefilter_samples: int = 64  # GGX samples per texel of specular mip 1, x2 per coarser mip (quality knob; 4096 = the
    # converged reference; environment/prefilter.py)
    specular_mips: int = 6  # prefiltered roughness levels, r = m / (mips - 1) (quality knob)
    # geometric specular AA: roughness widened by the normal's variance over the pixel (quality knob). Off by
    # default, as measured against the 64-spp truth: it removes the firefly but brightens the highlight's
    # surroundings (scene A: HDR PSNR +1.2 dB, 8-bit -2.1 dB; docs/rendering.md "Numerical guards")
    specular_aa: bool = False
    dfg: str = "table"  # IBL split-sum DFG: the float64 table | Karis's 2014 analytic fit (quality knob)
    # the HDR target: rgba16float (6e-5..65000, 11-bit mantissa) | rgba32float (float32; needs float32-filterable
    # and -blendable, else ConfigError; render/hdr_format.py) (quality knob)
    hdr_format: str = DEFAULT_HDR_FORMAT
    transparent_background: bool = False  # empty pixels: colour 0, alpha 0 (no sky, no background colour)
    shadows: str = "all"  # which lights cast: all (those that ask) | sun | none (see shadows/config.py)
    shadow: ShadowSettings = field(default_factory=ShadowSettings)  # the shadow knobs

    def validated(self) -> RenderSettings:
        for name, what in (("tonemap", "tonemapper"), ("view", "view"), ("normal_encoding", "normal encoding"),
                           ("geometry", "geometry mode"), ("lighting", "lighting mode"),
                           ("antialias", "antialias mode"), ("mip_filter", "mip filter"),
                           ("texture_pins", "texture pins"), ("vertex_fetch", "vertex fetch"),
                           ("light_loop", "light loop"), ("shadows", "shadow mode"), ("dfg", "DFG source"),
                           ("hdr_format", "HDR format")):
            value, allowed = getattr(self, name), CHOICES[name]
            if value not in allowed:
                raise ConfigError(f"unknown {what} {value!r}; choose one of {', '.join(allowed)}")
        # ranges whose uniforms are finite float32 (benzin.scene.limits); 2 ** exposure overflowed
        limits.number(self.exposure, "setting exposure (EV)", -limits.MAX_EXPOSURE_EV, limits.MAX_EXPOSURE_EV)
        for name in ("ambient", "env_intensity", "light_cutoff"):
            limits.number(getattr(self, name), f"setting {name}", lo=0.0)
        limits.number(self.render_scale, "setting render_scale")
        limits.vector(self.background, 3, "setting background", lo=0.0)
        limits.vector(self.sun.direction, 3, "setting sun.direction", nonzero=True)
        limits.color(self.sun.color, "setting sun.color")
        limits.intensity(self.sun.intensity, "setting sun.intensity")
        if not (0.05 <= self.render_scale <= 4.0):
            raise ConfigError(f"render_scale {self.render_scale} outside 0.05..4")
        if self.cube_size < 8 or self.cube_size & (self.cube_size - 1):
            raise ConfigError(f"cube_size {self.cube_size} must be a power of two >= 8")
        if not (1 <= int(self.prefilter_samples) <= MAX_SAMPLES and 2 <= int(self.specular_mips) <= 16):
            raise ConfigError(f"prefilter_samples {self.prefilter_samples} (1..{MAX_SAMPLES}) or specular_mips "
                              f"{self.specular_mips} (2..16) out of range")
        if not isinstance(self.specular_aa, (bool, np.bool_)):
            raise ConfigError(f"setting specular_aa must be true or false, got {self.specular_aa!r}")
        if isinstance(self.shadow, dict):  # from JSON / keyword arguments: RenderSettings(shadow={"taps": 4})
            try:
                self.shadow = ShadowSettings(**self.shadow)
            except TypeError as exc:
                raise ConfigError(f"RenderSettings.shadow: {exc}") from None
        self.shadow.validated()
        return self

    def copy(self, **changes) -> RenderSettings:
        return replace(self, **changes)
