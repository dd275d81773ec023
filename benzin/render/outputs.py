"""Every buffer a frame can hand back: the numpy contract of each, and the plan textures it is read from.

This is the one declaration of the outputs: the Python API (``Renderer.read``, ``render_outputs``),
``benzin render --outputs`` and the batch (``benzin/batch/outputs.py`` takes its dtypes and shapes
from here) all read it. Each output is a plain texture of the compiled plan (``sources``), so any
read-back -- ``Texture.read`` today, an asynchronous read-back ring -- can take it; turning the raw
texels into the documented array is ``output_decode.decode``, a pure numpy function of the raw
arrays and the ``FrameRecord`` captured when the frame was drawn.

=============  =====================  ================================================================
name           dtype, shape           meaning (produced by)
=============  =====================  ================================================================
color          uint8 (H, W, 4)        tonemapped sRGB + straight alpha (tonemap pass -> the output
               (uint16 when bits=16)  target; 16-bit: the HDR buffer tonemapped in float64 on the CPU)
hdr            float32 (H, W, 3)      linear radiance before exposure and tonemap (lighting -> ``hdr``)
alpha          uint8 (H, W)           coverage, 255 = opaque surface, 0 = background (``hdr``'s alpha)
depth          float32 (H, W)         distance along the camera axis (OpenCV z, metres), ``inf`` for
                                      background (``depth.linear`` pass from the depth buffer)
range          float32 (H, W)         distance from the eye along the pixel's ray, ``inf`` background
                                      (depth x the ray's length per unit z, on the CPU)
normal         float32 (H, W, 3)      world-space unit normals (shading normals), 0 = background
                                      (the G-buffer normal target, decoded on the CPU)
normal_camera  float32 (H, W, 3)      the same in camera space (OpenGL/glTF: x right, y up, z back)
albedo         float32 (H, W, 3)      linear base colour (G-buffer albedo target)
roughness      float32 (H, W)         perceptual roughness (G-buffer material target, r)
metallic       float32 (H, W)         metalness (G-buffer material target, g)
instance       uint32 (H, W)          entity id of the surface (``World`` entity ints), 0 = background
                                      (G-buffer ids target / visibility buffer: draw -> entity table)
semantic       uint32 (H, W)          semantic label id (``Semantic`` component), 0 = background or
                                      unlabelled (same ids texture: draw -> label table)
=============  =====================  ================================================================

G-buffer outputs (all but color, hdr, alpha) are one sample per output pixel, never filtered: the
G-buffer texel under the pixel centre (render_scale != 1 picks the nearest; SSAA the sample under the
centre of each s x s block, never a mean). They describe the nearest opaque or alpha-masked surface;
BLEND surfaces appear in color, hdr and alpha only, which under SSAA are the resolve's (filtered).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError

# Plan resource names (the renderer imports OUTPUT; the passes create the rest).
OUTPUT = "output"  # the display target the tonemap writes
HDR = "hdr"  # the lit linear image, alpha = coverage
DEPTH_LINEAR = "depth.linear"  # r32float distance along the camera axis
IDS = "gb.ids"  # r32uint draw + 1 (raster and compute paths); the visibility path reads "vis" (rg32uint)


@dataclass(frozen=True)
class OutputKind:
    name: str
    dtype: str  # numpy dtype name of the array
    channels: int  # 0: (H, W); else (H, W, channels)
    what: str

    def shape(self, width: int, height: int) -> tuple:
        return (height, width) if self.channels == 0 else (height, width, self.channels)


OUTPUTS = {o.name: o for o in (
    OutputKind("color", "uint8", 4, "tonemapped sRGB colour with straight alpha (uint16 for 16 bits)"),
    OutputKind("hdr", "float32", 3, "linear HDR radiance before exposure and tonemap"),
    OutputKind("alpha", "uint8", 0, "coverage: 255 opaque surface, 0 background"),
    OutputKind("depth", "float32", 0, "distance along the camera axis (OpenCV z), inf for background"),
    OutputKind("range", "float32", 0, "distance from the eye along the pixel's ray, inf for background"),
    OutputKind("normal", "float32", 3, "world-space unit normals, 0 for background"),
    OutputKind("normal_camera", "float32", 3, "camera-space unit normals (x right, y up, z back), 0 for background"),
    OutputKind("albedo", "float32", 3, "linear base colour"),
    OutputKind("roughness", "float32", 0, "perceptual roughness"),
    OutputKind("metallic", "float32", 0, "metalness"),
    OutputKind("instance", "uint32", 0, "entity id, 0 for background"),
    OutputKind("semantic", "uint32", 0, "semantic label id, 0 for background and unlabelled surfaces"),
)}
OUTPUT_NAMES = tuple(OUTPUTS)
DEFAULT_OUTPUTS = ("color",)
ID_OUTPUTS = frozenset({"instance", "semantic"})
# Outputs that need the lighting pass (the rest are read from the G-buffer only).
LIT_OUTPUTS = frozenset({"color", "hdr", "alpha"})


def check_outputs(names, argument: str = "outputs") -> tuple:
    """``names`` (a name, a comma list or an iterable) as a tuple of known output names, in order."""
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    try:
        names = tuple(dict.fromkeys(names))
    except TypeError:
        raise ConfigError(f"{argument} must be output names, got {names!r}") from None
    bad = [n for n in names if n not in OUTPUTS]
    if bad or not names:
        what = f"unknown {', '.join(map(repr, bad))}" if bad else "none given"
        raise ConfigError(f"{argument}: {what}; choose from {', '.join(OUTPUT_NAMES)}")
    return names


def sources(name: str, gbuffer, color_bits: int = 8) -> tuple:
    """The plan resources output ``name`` is decoded from, for a frame whose G-buffer is ``gbuffer``."""
    if name == "color":
        return (HDR,) if color_bits == 16 else (OUTPUT,)
    if name in ("hdr", "alpha"):
        return (HDR,)
    if name in ("depth", "range"):
        return (DEPTH_LINEAR,)
    if name in ("normal", "normal_camera"):
        return (gbuffer.normal, gbuffer.material)  # the material target's alpha marks covered pixels
    if name == "albedo":
        return (gbuffer.albedo, gbuffer.material)
    if name in ("roughness", "metallic"):
        return (gbuffer.material,)
    if name in ID_OUTPUTS:
        return (gbuffer.ids,)
    raise ConfigError(f"unknown output {name!r}; choose from {', '.join(OUTPUT_NAMES)}")


def plan_outputs(names, gbuffer, color_bits: int = 8) -> tuple:
    """Every resource the frame must keep readable for ``names`` (what build_frame_graph marks)."""
    return tuple(dict.fromkeys(r for n in names for r in sources(n, gbuffer, color_bits)))
