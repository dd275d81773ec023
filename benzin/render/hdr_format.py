"""The HDR target's format (``RenderSettings.hdr_format``): its choices, what its writes are clamped to, the
shader defines that carry it, and the adapter check. Every pass that reads or writes the HDR image takes the
frame's one choice (``FrameFeatures.hdr_format``) and these defines; nothing else names the format.

- ``rgba16float`` (default, 8 B/pixel): radiance x 2^EV within 6e-5..65000 (writes clamped to 65000, just
  under f16's 65504, so overflow never becomes +Inf), 11-bit mantissa (one rounding: 4.9e-4 relative);
- ``rgba32float`` (16 B/pixel): float32's range and 24-bit mantissa for the read-back HDR (``read_hdr``,
  outputs "hdr", EXR), writes clamped to 1e36 (HDR_MAX below). Sampled through filtering samplers (the
  tonemap's upscaling, the transmission pass reading hdr.opaque) and blended onto (BLEND batches), so it needs
  the adapter's ``float32-filterable`` and ``float32-blendable``; OpenGL llvmpipe lacks them: a ConfigError
  naming the setting (a precision the caller asked for is never silently dropped).
"""

from __future__ import annotations

from ..errors import ConfigError

DEFAULT_HDR_FORMAT = "rgba16float"
# format -> the largest value an HDR write keeps (the shaders' HDR_MAX): f16 stops at 65504; float32 at 3.4e38.
# 1e36 for float32 leaves room for the sums of HDR values made in float32 before they are normalised: the SSAA
# resolve's weighted sum of up to 16 x 16 samples (aa_resolve.wgsl), the blend unit's src * alpha + dst.
HDR_MAX = {"rgba16float": 65000.0, "rgba32float": 1.0e36}
HDR_FORMATS = tuple(HDR_MAX)
FORMAT_FEATURES = {"rgba32float": ("float32-filterable", "float32-blendable")}  # beyond WebGPU's core


def hdr_defines(fmt: str) -> dict:
    """The defines of a shader that writes the HDR target: its storage format and its clamp (common_brdf.wgsl).
    None for the default, which the generated layouts and common_brdf.wgsl assume without them: the default's
    shaders (and their cache keys, describe()) are the same as before the knob existed."""
    return {} if fmt == DEFAULT_HDR_FORMAT else {"HDR_FORMAT": fmt, "HDR_MAX": f"{HDR_MAX[fmt]:.6e}"}


def checked_hdr_format(device, fmt: str) -> str:
    """``fmt`` if the device can use it as the HDR target, else a ConfigError naming the setting."""
    missing = [f for f in FORMAT_FEATURES.get(fmt, ()) if not device.has(f)]
    if missing:
        raise ConfigError(f"RenderSettings.hdr_format {fmt!r} needs the adapter feature(s) {', '.join(missing)}, "
                          f"which {device.name} lacks; use {DEFAULT_HDR_FORMAT!r}")
    return fmt
