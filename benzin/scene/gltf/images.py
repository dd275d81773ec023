"""Decoding glTF images (files, data URIs, bufferViews) to (H, W, 4) uint8 RGBA with imageio."""

from __future__ import annotations

import warnings

import numpy as np

from ...errors import AssetError
from ..model import Image
from . import image_cache
from .container import decode_data_uri, load_buffer_view, read_uri_file, resolve_uri
from .document import Document
from .image_sources import undecodable_reason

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


def image_shape(raw) -> tuple:
    """(height, width) of the first frame, read from the header only (nothing is decoded)."""
    import imageio.v3 as iio

    with warnings.catch_warnings():  # imageio's plugin probing warns about its own deprecations
        warnings.simplefilter("ignore")
        props = iio.improps(raw, index=0)
    if len(props.shape) < 2:
        raise ValueError(f"not a 2D image (shape {props.shape})")
    return int(props.shape[0]), int(props.shape[1])


def decode_bytes(raw, budget=None, where=None) -> np.ndarray:
    """First frame of an encoded image -> (H, W, 4) uint8; the size is checked before decoding.

    The canvas is read from the header and refused above ``MAX_PIXELS`` or the decode budget
    *before* any pixel is decoded, and only the first frame is decoded: an animated GIF used to be
    expanded frame by frame at full canvas size first (62 kB of file -> 96 GB).
    """
    raw = bytes(raw)
    check_canvas(raw, budget, where)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _decode_checked(raw)


def check_canvas(raw: bytes, budget=None, where=None) -> None:
    """The header's canvas against ``MAX_PIXELS`` and the decode budget (charged here)."""
    check_size(*image_shape(raw), budget, where)


def check_size(h: int, w: int, budget=None, where=None) -> None:
    """A canvas of h x w against ``MAX_PIXELS`` and the decode budget (charged here)."""
    if h * w > MAX_PIXELS:
        raise ImageTooLarge(f"image of {w}x{h} pixels is larger than the {MAX_PIXELS} pixels benzin decodes")
    if budget is not None:
        # the decoder's array (up to 16-bit RGBA) plus the RGBA8 copy kept
        budget.charge(h * w * (8 + 4), where, f"decoding a {w}x{h} image")


def _decode_checked(raw: bytes) -> np.ndarray:
    # (no warnings filter here: catch_warnings is process-global and not safe on worker threads)
    import imageio.v3 as iio

    a = iio.imread(raw, index=0)
    if a.ndim == 4:  # a multi-frame reader that ignored index=0
        a = a[0]
    return to_rgba8(a)


class ImageTooLarge(ValueError):
    """A header declares more pixels than benzin will decode (refused, not tolerated)."""


def load_images(doc: Document, count: int, parallel_map=None) -> list:
    """``/images/0 .. count-1`` as ``Image`` (or ``None``: undecodable, loaded with one warning; the glTF
    validator only warns and the material renders without that texture).

    The same URI or bufferView listed by several images is read and decoded once (the Image objects
    share the pixels). Sources are read and their canvases checked against the decode budget in file
    order, on this thread (the first refusal raises, as before); only the decoding itself is handed to
    ``parallel_map`` (``workers.thread_map``: PIL decodes without the GIL), with library warnings
    silenced on this thread for the whole map; the undecodable ones are then warned about in file order.
    A source decoded before comes from the disk cache (``image_cache``): same checks and budget charge,
    its canvas taken from the cached pixels; the ones decoded here are stored for the next load.
    """
    refs, todo = [], {}  # per image (name, cache key); key -> (raw, source, where) still to decode
    for index in range(count):
        where = f"/images/{index}"
        img = doc.obj("images", index, where)  # pygltflib.Image
        name = doc.get(img, "name", where, "str", f"image{index}")
        uri = doc.get(img, "uri", where, "str", None)
        bv = doc.get(img, "bufferView", where, "int", None)
        if uri is None and bv is None:
            doc.fail(where, "image has neither uri nor bufferView")
        key = ("image", uri if uri is not None else bv)
        refs.append((name, key))
        if key in doc.cache or key in todo:
            continue
        if uri is not None and uri.startswith("data:"):
            raw, source = decode_data_uri(doc, uri, where + "/uri"), "data-uri"
        elif uri is not None:
            raw, source = read_uri_file(doc, uri, where + "/uri"), str(resolve_uri(doc, uri, where + "/uri"))
        else:
            data, _ = load_buffer_view(doc, bv, where + "/bufferView")
            raw, source = data, f"bufferView {bv}"
        raw = bytes(raw)
        reason = undecodable_reason(raw, doc.get(img, "mimeType", where, "str", None))
        if reason is not None:  # only reached through an extension benzin skips (the loader warned once)
            doc.cache[key] = (np.full((1, 1, 4), 255, np.uint8), f"{source} ({reason})", where, None)
            continue
        disk_key = image_cache.image_key(raw)
        pixels = image_cache.cached_pixels(disk_key, MAX_PIXELS, doc.budget)
        try:
            if pixels is not None:
                check_size(pixels.shape[0], pixels.shape[1], doc.budget, where)
            else:
                check_canvas(raw, doc.budget, where)
        except (AssetError, ImageTooLarge) as exc:
            doc.fail(where, str(exc.cause if isinstance(exc, AssetError) else exc))
        except Exception as exc:  # an unreadable header: undecodable (below)
            doc.cache[key] = (None, source, where, exc)
            continue
        if pixels is not None:
            doc.cache[key] = (pixels, source, where, None)
            continue
        todo[key] = (raw, source, where, disk_key)

    def decode(item):
        try:
            pixels = _decode_checked(item[0])
        except Exception as exc:  # imageio raises many types for bad data; all mean "undecodable"
            return None, exc
        image_cache.store_pixels(item[3], pixels)
        return pixels, None

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        decoded = (parallel_map or (lambda fn, xs: [fn(x) for x in xs]))(decode, list(todo.values()))
    for (key, (_, source, where, _)), (pixels, exc) in zip(todo.items(), decoded):
        doc.cache[key] = (pixels, source, where, exc)
    out, warned = [], set()
    for name, key in refs:
        pixels, source, where, exc = doc.cache[key]
        if exc is not None and key not in warned:
            warned.add(key)
            warnings.warn(f"{doc.path}: {where} could not be decoded "
                          f"({source}: {type(exc).__name__}: {str(exc)[:120]}); "
                          "textures using it are left out", stacklevel=3)
        out.append(None if pixels is None else Image(name=name, pixels=pixels, source=source))
    return out
