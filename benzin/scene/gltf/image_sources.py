"""Which image a texture samples: the core ``source`` or an extension's (EXT_texture_webp, KHR_texture_basisu).

- EXT_texture_webp: decoded by Pillow (through imageio) when Pillow was built with WebP, which the
  wheels on PyPI are; preferred over the core source (a PNG/JPEG fallback, when the file has one).
- KHR_texture_basisu (KTX2 with Basis Universal supercompression): no well-kept transcoder is available to
  benzin (the Khronos binding ``pyktx`` ships no wheel and needs a separately built libktx, which Debian does
  not package; ``opengl-basisu`` has only alpha pre-releases; ``alktx2`` declares no license; the packages
  checked and why: docs/rendering.md "Not decoded / refused"), so it is not supported: a file requiring it is
  refused by the loader naming the extension, an optional use falls back to the core source with one
  warning per file, and a texture with only a KTX2 image is dropped (its material samples the factor alone).
"""

from __future__ import annotations

from PIL import features

WEBP = "EXT_texture_webp"
BASISU = "KHR_texture_basisu"
IMAGE_EXTENSIONS = frozenset({WEBP} if features.check("webp") else ())
KTX2_MAGIC = b"\xabKTX 20\xbb\r\n\x1a\n"


def texture_source(doc, tex: dict, tp: str):
    """The image index a texture samples, or None (none decodable)."""
    exts = doc.extensions(tex, tp)
    for name in (WEBP,):
        e = exts.get(name)
        if isinstance(e, dict) and name in IMAGE_EXTENSIONS:
            src = doc.ref(e, "source", f"{tp}/extensions/{name}", "images")
            if src is not None:
                return src
    return doc.ref(tex, "source", tp, "images")


def undecodable_reason(raw: bytes, mime: str | None) -> str | None:
    """Why an image cannot be decoded by benzin at all (KTX2), None when it should decode."""
    if mime == "image/ktx2" or bytes(raw[:12]) == KTX2_MAGIC:
        return "KTX2 / Basis Universal (KHR_texture_basisu) has no transcoder in benzin"
    return None
