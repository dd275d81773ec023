"""Decoded glTF images on disk (``benzin.cache`` namespace ``images``): a known file skips the PNG/JPEG decode.

A first frame of DamagedHelmet on a CPU spent ~1 CPU s decoding its five 2048² images (and 0.5 s
importing imageio to read their headers); from this cache the same pixels cost one read and one
SHA-256 check. The key is the encoded bytes' SHA-256 and length, the imageio and Pillow versions (libjpeg
versions may round differently) and ``FORMAT`` (bump it when ``images.to_rgba8`` changes). What an
entry holds is checked before it is trusted: one uint8 (H, W, 4) array within ``limit_pixels``; any
other content is a miss, and the image is decoded and its entry written again. Small images (under
``MIN_PIXELS``) are decoded every time: their decode is cheaper than a file. The namespace is bounded
(``MAX_BYTES``, least recently used entries go first).
"""

from __future__ import annotations

import numpy as np

from ...cache import DiskCache, content_digest, key_text

FORMAT = 1
MIN_PIXELS = 256 * 256  # (texture_levels.py imports it: one threshold for both caches)
MAX_BYTES = 1 << 30  # ~60 decoded 2048² images
_DISK = DiskCache("images", max_bytes=MAX_BYTES)  # (no I/O until used: the folder is resolved per access)


def decoder_versions() -> str:
    """imageio's and Pillow's versions (the decode goes through both; libjpeg versions may round differently),
    read from the installed packages' metadata: a warm load imports no decoder."""
    from importlib.metadata import PackageNotFoundError, version

    out = []
    for name in ("imageio", "pillow"):
        try:
            out.append(f"{name}={version(name)}")
        except PackageNotFoundError:
            out.append(f"{name}=none")
    return ",".join(out)


def image_key(raw: bytes) -> str:
    return key_text("decoded-image", FORMAT, decoder_versions(), len(raw), content_digest(raw))


def cached_pixels(key: str, limit_pixels: int, budget=None) -> np.ndarray | None:
    """The decoded (H, W, 4) uint8 pixels of ``key``, or None (not cached, disabled, or not a valid image).
    With a decode budget an entry is read only when the budget could pay for the pixels it may hold (its
    file size / 4; charged 12 bytes each, images.check_size): otherwise the image's own header decides
    (refused with the usual message, or decoded), and no entry is read into memory first."""
    if budget is not None:
        size = _DISK.entry_size(key)
        if size is None or budget.used + 3 * size > budget.limit:
            return None
    arrays = _DISK.get_arrays(key, names=("pixels",))
    if arrays is None:
        return None
    a = arrays.get("pixels")
    if (len(arrays) != 1 or a is None or a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 4
            or min(a.shape[:2]) < 1 or a.shape[0] * a.shape[1] > limit_pixels):
        return None  # a readable entry that is no image of ours: decoded again and overwritten
    return a


def store_pixels(key: str, pixels: np.ndarray) -> None:
    """Keep ``pixels`` (decoded from ``key``'s bytes) when large enough to be worth a file."""
    if pixels.shape[0] * pixels.shape[1] >= MIN_PIXELS:
        _DISK.put_arrays(key, {"pixels": np.ascontiguousarray(pixels)})
