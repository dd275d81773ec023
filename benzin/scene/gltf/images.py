"""Decoding glTF images (files, data URIs, bufferViews) to (H, W, 4) uint8 RGBA with imageio."""

from __future__ import annotations

import numpy as np

from ..model import Image
from .container import decode_data_uri, load_buffer_view, resolve_uri
from .document import Document

MAX_PIXELS = 1 << 28  # 16k x 16k; larger is refused rather than risking an enormous allocation


def to_rgba8(a: np.ndarray) -> np.ndarray:
    """Any decoded image (gray, gray+alpha, RGB, RGBA; 8/16-bit or float) -> (H, W, 4) uint8."""
    a = np.asarray(a)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3:
        raise ValueError(f"unexpected image shape {a.shape}")
    if a.dtype == np.uint16:
        a = (a >> 8).astype(np.uint8)
    elif a.dtype.kind == "f":
        a = (np.clip(a, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    elif a.dtype == np.bool_:
        a = a.astype(np.uint8) * 255
    elif a.dtype != np.uint8:
        a = np.clip(a, 0, 255).astype(np.uint8)
    c = a.shape[2]
    h, w = a.shape[:2]
    out = np.empty((h, w, 4), dtype=np.uint8)
    if c == 1:
        out[..., :3] = a
        out[..., 3] = 255
    elif c == 2:
        out[..., :3] = a[..., :1]
        out[..., 3] = a[..., 1]
    elif c == 3:
        out[..., :3] = a
        out[..., 3] = 255
    else:
        out[:] = a[..., :4]
    return out


def decode_bytes(raw: bytes) -> np.ndarray:
    import imageio.v3 as iio

    a = iio.imread(bytes(raw))
    if a.ndim == 4:  # animated GIF / multi-page: first frame
        a = a[0]
    if a.shape[0] * a.shape[1] > MAX_PIXELS:
        raise ValueError(f"image of {a.shape[1]}x{a.shape[0]} pixels is too large")
    return to_rgba8(a)


def load_image(doc: Document, index: int) -> Image:
    where = f"/images/{index}"
    img = doc.obj("images", index, where)  # pygltflib.Image
    name = doc.get(img, "name", where, "str", f"image{index}")
    uri = doc.get(img, "uri", where, "str", None)
    bv = doc.get(img, "bufferView", where, "int", None)
    if uri is not None:
        if uri.startswith("data:"):
            raw, source = decode_data_uri(doc, uri, where + "/uri"), "data-uri"
        else:
            file = resolve_uri(doc, uri, where + "/uri")
            try:
                raw = file.read_bytes()
            except OSError:
                doc.fail(where + "/uri", f"image file {uri!r} not found")
            source = str(file)
    elif bv is not None:
        data, _ = load_buffer_view(doc, bv, where + "/bufferView")
        raw, source = bytes(data), f"bufferView {bv}"
    else:
        doc.fail(where, "image has neither uri nor bufferView")
    try:
        pixels = decode_bytes(raw)
    except Exception as exc:  # imageio raises many types for bad data; all mean "undecodable"
        doc.fail(where, f"could not decode image ({source}): {type(exc).__name__}: {exc}")
    return Image(name=name, pixels=pixels, source=source)
