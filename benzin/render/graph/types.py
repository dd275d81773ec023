"""The render graph's vocabulary: the error type, resource descriptions and the usage names.

Kept apart from ``graph.py`` so the compile steps, the plan and the transient pool can import these
without importing the builder (no import cycles, one concept per module).
"""

from __future__ import annotations

from dataclasses import dataclass

import wgpu

from ...errors import BenzinError
from ...gpu.formats import bytes_per_texel, format_info, mip_count, mip_size


class GraphError(BenzinError):
    """A render graph declared something impossible; the message names the pass and the resource."""


@dataclass(frozen=True)
class TextureDesc:
    """A transient texture. ``size=None`` means the screen size times ``scale`` (re-evaluated per compile).

    ``mips=0`` asks for the full chain. ``clear`` is the colour (or depth in ``clear[0]``) that the first
    writer's attachment clears to; ``None`` means the first writer loads whatever is there (undefined).
    """

    format: str
    size: tuple[int, int] | None = None
    scale: float = 1.0
    mips: int = 1
    layers: int = 1
    dimension: str = "2d"
    clear: tuple | None = None

    def __post_init__(self):
        try:
            format_info(self.format)
        except BenzinError as exc:
            raise GraphError(str(exc)) from None
        if self.dimension not in ("2d", "2d-array", "cube"):
            raise GraphError(f"texture dimension {self.dimension!r} must be '2d', '2d-array' or 'cube'")
        if self.size is not None and (len(self.size) != 2 or min(self.size) < 1):
            raise GraphError(f"texture size {self.size!r} must be (width, height) of at least 1x1")
        if not self.scale > 0 or self.mips < 0 or self.layers < 1:
            raise GraphError(f"texture {self.format}: scale {self.scale}, mips "
                             f"{self.mips}, layers {self.layers} are out of range")

    def resolve_size(self, screen: tuple[int, int]) -> tuple[int, int]:
        """The size in texels for a given screen size (absolute sizes ignore the screen)."""
        if self.size is not None:
            return int(self.size[0]), int(self.size[1])
        return max(1, round(screen[0] * self.scale)), max(1, round(screen[1] * self.scale))

    def resolve_mips(self, size) -> int:
        full = mip_count(*size)
        return full if self.mips == 0 else min(self.mips, full)

    def resolve_layers(self) -> int:
        return 6 if self.dimension == "cube" and self.layers == 1 else self.layers

    def nbytes(self, size) -> int:
        """GPU bytes of all mips and layers, before driver padding (same rule as ``Texture.nbytes``)."""
        per = bytes_per_texel(self.format)
        total = sum(w * h for w, h in (mip_size(*size, m) for m in range(self.resolve_mips(size))))
        return total * per * self.resolve_layers()


# usage_hint words of BufferDesc: flags a buffer needs for uses the graph does not see (vertex fetch...).
_BUFFER_HINTS = {
    "vertex": wgpu.BufferUsage.VERTEX, "index": wgpu.BufferUsage.INDEX, "indirect": wgpu.BufferUsage.INDIRECT,
    "uniform": wgpu.BufferUsage.UNIFORM, "storage": wgpu.BufferUsage.STORAGE,
}


@dataclass(frozen=True)
class BufferDesc:
    """A transient buffer of ``size`` bytes; ``usage_hint`` is a word, a tuple of words or wgpu flags."""

    size: int
    usage_hint: object = None

    def __post_init__(self):
        if int(self.size) <= 0:
            raise GraphError(f"buffer size must be positive, got {self.size}")
        self.hint_flags()  # validate the words now, where the mistake was made

    def hint_flags(self) -> int:
        hint = self.usage_hint
        if hint is None:
            return 0
        if isinstance(hint, int):
            return int(hint)
        words = (hint,) if isinstance(hint, str) else tuple(hint)
        flags = 0
        for w in words:
            if w not in _BUFFER_HINTS:
                raise GraphError(f"buffer usage_hint {w!r} is not one of {sorted(_BUFFER_HINTS)}")
            flags |= _BUFFER_HINTS[w]
        return flags

    @property
    def nbytes(self) -> int:
        return (int(self.size) + 3) // 4 * 4  # benzin Buffers round up to 4 bytes


T, B = wgpu.TextureUsage, wgpu.BufferUsage

# usage name -> (texture flag, buffer flag); None where the use makes no sense for that kind.
READ_USAGES = {
    "sampled": (T.TEXTURE_BINDING, None),
    "storage-read": (T.STORAGE_BINDING, B.STORAGE),
    "attachment-read": (T.RENDER_ATTACHMENT, None),  # depth test against a depth buffer that is not written
    "copy-src": (T.COPY_SRC, B.COPY_SRC),
    "uniform": (None, B.UNIFORM),
    "storage-buffer": (None, B.STORAGE),
}
WRITE_USAGES = {
    "attachment": (T.RENDER_ATTACHMENT, None),
    "storage": (T.STORAGE_BINDING, B.STORAGE),
    "copy-dst": (T.COPY_DST, B.COPY_DST),
}
PASS_KINDS = ("render", "compute", "copy")

# Every transient texture can be copied out: a debugger or a readback never needs a recompile.
ALWAYS_TEXTURE = T.COPY_SRC
ALWAYS_BUFFER = B.COPY_SRC | B.COPY_DST  # benzin.gpu.Buffer adds these anyway


def flag_names(flags: int, kind: str) -> tuple[str, ...]:
    """Readable names of usage flags, e.g. ('RENDER_ATTACHMENT', 'TEXTURE_BINDING')."""
    enum = T if kind == "texture" else B
    return tuple(n for n in sorted(dir(enum)) if n.isupper() and int(getattr(enum,
                                                                             n)) and flags & int(getattr(enum, n)))
