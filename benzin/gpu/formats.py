"""Facts about the texture formats benzin uses: bytes per texel, numpy dtype, channel count."""

from __future__ import annotations

import numpy as np

from ..errors import GpuError

# format -> (bytes per texel, numpy dtype of one channel, channels)
FORMATS = {
    "r8unorm": (1, np.uint8, 1),
    "rg8unorm": (2, np.uint8, 2),
    "rgba8unorm": (4, np.uint8, 4),
    "rgba8unorm-srgb": (4, np.uint8, 4),
    "bgra8unorm": (4, np.uint8, 4),
    "bgra8unorm-srgb": (4, np.uint8, 4),
    "rgba8snorm": (4, np.int8, 4),
    "r16float": (2, np.float16, 1),
    "rg16float": (4, np.float16, 2),
    "rgba16float": (8, np.float16, 4),
    "r32float": (4, np.float32, 1),
    "rg32float": (8, np.float32, 2),
    "rgba32float": (16, np.float32, 4),
    "r32uint": (4, np.uint32, 1),
    "rg32uint": (8, np.uint32, 2),
    "rgba32uint": (16, np.uint32, 4),
    "rgb10a2unorm": (4, np.uint32, 1),
    "rg11b10ufloat": (4, np.uint32, 1),
    "rgba16unorm": (8, np.uint16, 4),
    "depth32float": (4, np.float32, 1),
    "depth24plus": (4, np.uint32, 1),
}


def format_info(fmt: str):
    try:
        return FORMATS[fmt]
    except KeyError:
        raise GpuError(f"texture format {fmt!r} is not known to benzin") from None


def bytes_per_texel(fmt: str) -> int:
    return format_info(fmt)[0]


def is_srgb(fmt: str) -> bool:
    return fmt.endswith("-srgb")


def is_depth(fmt: str) -> bool:
    return fmt.startswith("depth")


def mip_count(width: int, height: int) -> int:
    """Full mip chain length for a width x height texture."""
    return int(np.floor(np.log2(max(width, height, 1)))) + 1


def mip_size(width: int, height: int, level: int):
    return max(1, width >> level), max(1, height >> level)
