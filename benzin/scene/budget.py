"""The loading memory budget: a cap on the bytes benzin decodes for one model file.

A glTF file is a few kilobytes of JSON that may ask for gigabytes: accessors without a bufferView
are zeros of any count, images declare any canvas, ``EXT_mesh_gpu_instancing`` any instance count.
Every importer allocation that grows with a number from the file (file reads, accessor arrays and
their float copies, un-welded vertices, decoded images, instance matrices) is *charged* here before
it is made; going over the cap is an ``AssetError`` naming the file, the place and the sizes, so a
hostile file fails in milliseconds instead of exhausting memory. See docs/reliability.md.

The cap is ``DEFAULT_MAX_DECODED_BYTES`` (2 GiB), or the ``BENZIN_MAX_DECODED_BYTES`` environment
variable (bytes; suffixes K, M, G allowed), or ``load_model(..., max_decoded_bytes=N)``.
"""

from __future__ import annotations

import os
import re

from ..errors import AssetError, ConfigError

DEFAULT_MAX_DECODED_BYTES = 2 << 30
ENV_VAR = "BENZIN_MAX_DECODED_BYTES"
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30}


def parse_bytes(text, what: str = ENV_VAR) -> int:
    """``"512M"`` -> 536870912; a ConfigError naming ``what`` otherwise."""
    m = re.fullmatch(r"\s*(\d+)\s*([KMG]?)i?B?\s*", str(text), re.IGNORECASE)
    if not m or int(m.group(1)) < 1:
        raise ConfigError(f"{what} must be a positive byte count such as 2147483648 or 512M, got {text!r}")
    return int(m.group(1)) * _UNITS[m.group(2).upper()]


def default_limit() -> int:
    env = os.environ.get(ENV_VAR)
    return parse_bytes(env) if env else DEFAULT_MAX_DECODED_BYTES


def format_bytes(n: int) -> str:
    for unit, size in (("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{n} bytes"


class DecodeBudget:
    """Counts the bytes decoded for one file; ``charge`` refuses what would go over ``limit``."""

    def __init__(self, file, limit: int | None = None):
        self.file = str(file)
        if limit is None:
            limit = default_limit()
        if isinstance(limit, bool) or not isinstance(limit, int) or limit < 1:
            raise ConfigError(f"max_decoded_bytes must be a positive integer, got {limit!r}")
        self.limit = limit
        self.used = 0

    def charge(self, nbytes, where, what: str) -> None:
        """Account for ``nbytes`` about to be allocated for ``what`` at ``where`` (pointer/offset)."""
        nbytes = int(nbytes)
        if self.used + nbytes > self.limit:
            raise AssetError(self.file, where,
                             f"{what} needs {format_bytes(nbytes)}, which would bring the data decoded for this file "
                             f"to {format_bytes(self.used + nbytes)}, over the limit of {format_bytes(self.limit)} "
                             f"(raise it with max_decoded_bytes= or {ENV_VAR})")
        self.used += nbytes
