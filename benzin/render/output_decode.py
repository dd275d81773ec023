"""Raw texels of a frame's plan textures -> the documented output arrays (see outputs.py).

``decode(name, raw, record)`` is pure numpy: ``raw`` maps plan resource names to what a read-back
returned (``Texture.read()``: (h, w[, c]) of the texture's own dtype), ``record`` is the
``FrameRecord`` the renderer captured when it drew the frame (sizes, camera, G-buffer encoding, the
draw -> entity / label tables). So a read-back that runs later (an asynchronous ring) decodes exactly
what that frame drew, whatever the scene became since.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..color import SRGB8_TO_LINEAR, linear_to_srgb
from .outputs import DEPTH_LINEAR, HDR, OUTPUT, OUTPUTS


@dataclass
class FrameRecord:
    """What decoding one frame's textures needs, captured when the frame was drawn."""

    output_size: tuple  # (width, height) of the output
    internal_size: tuple  # (width, height) of the G-buffer (render_scale)
    gbuffer: object  # bindings.GBuffer of the frame
    view_from_world: np.ndarray  # float64 4x4
    clip_from_view: np.ndarray  # float64 4x4, at the output's aspect
    orthographic: bool
    tonemap: str
    exposure: float  # EV; the HDR target is pre-exposed by 2^EV
    transparent_background: bool
    instance_table: np.ndarray  # uint32, draw + 1 -> entity id (0 -> 0)
    semantic_table: np.ndarray  # uint32, draw + 1 -> semantic id
    instance_names: dict = field(default_factory=dict)  # entity id -> name
    semantic_names: dict = field(default_factory=dict)  # semantic id -> label
    camera: object = None  # the camera the frame was drawn from (for to_dict)


def nearest(a: np.ndarray, size) -> np.ndarray:
    """``a`` (h, w, ...) resampled to ``size`` (W, H) by taking the texel under each pixel centre."""
    w, h = size
    if a.shape[0] == h and a.shape[1] == w:
        return a
    rows = np.minimum(((np.arange(h) + 0.5) * a.shape[0] / h).astype(np.int64), a.shape[0] - 1)
    cols = np.minimum(((np.arange(w) + 0.5) * a.shape[1] / w).astype(np.int64), a.shape[1] - 1)
    return a[rows][:, cols]


def oct_decode(e: np.ndarray) -> np.ndarray:
    """Octahedral [-1, 1]^2 -> unit vectors (the inverse of common_normal.wgsl's oct_encode)."""
    e = np.asarray(e, np.float64)
    n = np.stack([e[..., 0], e[..., 1], 1.0 - np.abs(e[..., 0]) - np.abs(e[..., 1])], axis=-1)
    t = np.clip(-n[..., 2], 0.0, 1.0)
    n[..., 0] += np.where(n[..., 0] >= 0, -t, t)
    n[..., 1] += np.where(n[..., 1] >= 0, -t, t)
    return n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)


def _covered(raw, rec) -> np.ndarray:
    """Pixels a surface covers: the G-buffer material target's alpha (1 written, 0 cleared)."""
    return nearest(raw[rec.gbuffer.material], rec.output_size)[..., 3] > 127


def _world_normals(raw, rec) -> np.ndarray:
    gb = rec.gbuffer
    e = nearest(raw[gb.normal], rec.output_size)
    if "NORMAL_OCT" in gb.define_dict:
        xy = e[..., :2].astype(np.float64)
        n = oct_decode(xy / 255.0 * 2.0 - 1.0 if e.dtype == np.uint8 else xy)  # rg8unorm stores oct * 0.5 + 0.5
    else:
        n = e[..., :3].astype(np.float64)
        n = n / np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
    return np.where(_covered(raw, rec)[..., None], n, 0.0)


def _pixel_rays(rec) -> np.ndarray:
    """View-space ray directions through every output pixel centre, scaled to unit distance along -z."""
    w, h = rec.output_size
    x = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    y = 1.0 - (np.arange(h) + 0.5) / h * 2.0
    xx, yy = np.meshgrid(x, y)
    inv = np.linalg.inv(np.asarray(rec.clip_from_view, np.float64))
    far = np.stack([xx, yy, np.full_like(xx, 0.5), np.ones_like(xx)], -1) @ inv.T
    near = np.stack([xx, yy, np.ones_like(xx), np.ones_like(xx)], -1) @ inv.T
    d = far[..., :3] / far[..., 3:4] - near[..., :3] / near[..., 3:4]
    return d / -d[..., 2:3]


def _color16(raw, rec) -> np.ndarray:
    from .api.tonemap_cpu import tonemap

    hdr = nearest(raw[HDR], rec.output_size).astype(np.float64)  # pre-exposed: radiance x 2^EV
    rgb, a = hdr[..., :3], np.clip(hdr[..., 3], 0.0, 1.0)
    if rec.transparent_background:
        rgb = np.where(a[..., None] > 0, rgb / np.maximum(a, 1e-30)[..., None], 0.0)  # un-premultiply
    else:
        a = np.ones_like(a)
    out = np.concatenate([linear_to_srgb(tonemap(rgb, 0.0, rec.tonemap)), a[..., None]], -1)  # exposed already
    return np.round(out * 65535.0).astype(np.uint16)


def decode(name: str, raw: dict, rec: FrameRecord, color_bits: int = 8) -> np.ndarray:
    """Output ``name`` of the frame ``rec`` from the raw texels of ``sources(name, ...)``."""
    size, gb = rec.output_size, rec.gbuffer
    if name == "color":
        return _color16(raw, rec) if color_bits == 16 else np.ascontiguousarray(raw[OUTPUT])
    if name == "hdr":  # the target holds radiance x 2^EV (pre-exposed): divided back in float64
        rgb = nearest(raw[HDR], size)[..., :3].astype(np.float64) / np.exp2(float(rec.exposure))
        return np.ascontiguousarray(rgb, dtype=np.float32)
    if name == "alpha":
        a = nearest(raw[HDR], size)[..., 3].astype(np.float64)
        return np.round(np.clip(a, 0.0, 1.0) * 255.0).astype(np.uint8)
    if name in ("depth", "range"):
        z = np.ascontiguousarray(nearest(raw[DEPTH_LINEAR], size), dtype=np.float32)
        if name == "depth" or rec.orthographic:
            return z
        scale = np.linalg.norm(_pixel_rays(rec), axis=-1)
        with np.errstate(invalid="ignore"):
            return (z.astype(np.float64) * scale).astype(np.float32)
    if name == "normal":
        return _world_normals(raw, rec).astype(np.float32)
    if name == "normal_camera":
        r = np.asarray(rec.view_from_world, np.float64)[:3, :3]
        n = _world_normals(raw, rec) @ r.T
        n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)  # a scaled view matrix stays unit
        return n.astype(np.float32)
    if name == "albedo":
        a = nearest(raw[gb.albedo], size)[..., :3]
        lin = SRGB8_TO_LINEAR[a] if a.dtype == np.uint8 else a.astype(np.float32)
        return np.where(_covered(raw, rec)[..., None], lin, 0.0).astype(np.float32)
    if name in ("roughness", "metallic"):
        m = nearest(raw[gb.material], size)[..., 0 if name == "roughness" else 1]
        return (m.astype(np.float32) / 255.0).astype(np.float32)
    if name in ("instance", "semantic"):
        ids = nearest(raw[gb.ids], size)
        ids = ids[..., 0] if ids.ndim == 3 else ids
        table = rec.instance_table if name == "instance" else rec.semantic_table
        return table[np.minimum(ids, len(table) - 1)]
    raise KeyError(name)


def decode_all(names, raw: dict, rec: FrameRecord, color_bits: int = 8) -> dict:
    """{name: array} for ``names``, each checked against its declared dtype."""
    out = {}
    for n in names:
        a = decode(n, raw, rec, color_bits)
        want = "uint16" if (n == "color" and color_bits == 16) else OUTPUTS[n].dtype
        assert a.dtype == np.dtype(want), (n, a.dtype, want)
        out[n] = a
    return out

