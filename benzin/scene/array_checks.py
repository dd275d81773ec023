"""Checks for arrays and materials handed to benzin from Python: one ConfigError naming the argument.

Used by :mod:`benzin.scene.arrays` and :mod:`benzin.scene.trimesh_convert`. Every check happens
before anything is built, and every message says which function, which argument, what was
expected and what came (shape, dtype, the first bad row).
"""

from __future__ import annotations

import numbers

import numpy as np

from ..color import srgb_to_linear  # noqa: F401  (trimesh_convert uses it as chk.srgb_to_linear)
from ..errors import ConfigError
from .model import Material, TextureRef, plain_material

FLOAT32_MAX = float(np.finfo(np.float32).max)
MAX_VERTICES = 2**32 - 1  # indices are uint32
ALPHA_MODES = ("OPAQUE", "MASK", "BLEND")


def _fail(fn: str, arg: str, msg: str):
    raise ConfigError(f"{fn}: {arg}: {msg}")


def numeric_array(fn: str, arg: str, value, kinds: str = "fiu") -> np.ndarray:
    """``value`` as an ndarray whose dtype kind is one of ``kinds`` (no bool, complex, object, str)."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as exc:
        _fail(fn, arg, f"not an array ({exc})")
    if a.dtype.kind not in kinds:
        want = {"f": "floats", "i": "integers", "u": "integers"}
        names = sorted({want[k] for k in kinds})
        _fail(fn, arg, f"expected {' or '.join(names)}, got dtype {a.dtype}")
    return a


def _first_bad_row(mask: np.ndarray) -> int:
    return int(np.argwhere(mask.reshape(len(mask), -1).any(axis=1))[0][0])


def float_rows(fn: str, arg: str, value, cols, n: int | None = None, lo=None, hi=None) -> np.ndarray:
    """An (N, c) array of finite numbers (c in ``cols``) as float32; N == ``n`` when given.

    Values are checked in float64 before the cast, and must fit float32 (a value that would become
    Inf on the GPU is refused here, not drawn as garbage). ``lo``/``hi`` bound every element.
    """
    cols = (cols,) if isinstance(cols, int) else tuple(cols)
    a = numeric_array(fn, arg, value)
    want = " or ".join(f"(N, {c})" for c in cols)
    if a.ndim != 2 or a.shape[1] not in cols:
        _fail(fn, arg, f"expected shape {want}, got {a.shape}")
    if n is None and a.shape[0] == 0:
        _fail(fn, arg, "is empty")
    if n is not None and a.shape[0] != n:
        _fail(fn, arg, f"has {a.shape[0]} rows but positions has {n}")
    d = a.astype(np.float64, copy=False)
    bad = ~np.isfinite(d)
    if bad.any():
        _fail(fn, arg, f"NaN or Inf (first at row {_first_bad_row(bad)})")
    big = np.abs(d) > FLOAT32_MAX
    if big.any():
        _fail(fn, arg, f"value beyond float32 range (first at row {_first_bad_row(big)})")
    if lo is not None and (d < lo).any():
        _fail(fn, arg, f"values must be >= {lo} (first at row {_first_bad_row(d < lo)})")
    if hi is not None and (d > hi).any():
        _fail(fn, arg, f"values must be <= {hi} (first at row {_first_bad_row(d > hi)})")
    return np.ascontiguousarray(a, dtype=np.float32)


def positions(fn: str, value, arg: str = "positions") -> np.ndarray:
    p = float_rows(fn, arg, value, 3)
    if len(p) > MAX_VERTICES:
        _fail(fn, arg, f"{len(p):,} vertices exceed the uint32 index range")
    return p


ELEMENT_NAMES = {1: "position", 2: "segment", 3: "triangle"}


def indices(fn: str, value, n_vertices: int, per: int, arg: str = "indices") -> np.ndarray:
    """Integer indices, (M, per) or flat (M*per,), all in [0, n_vertices) -> flat uint32."""
    a = numeric_array(fn, arg, value, "iu")
    what = ELEMENT_NAMES[per]
    if a.ndim == 2 and a.shape[1] == per:
        a = a.reshape(-1)
    elif a.ndim != 1:
        _fail(fn, arg, f"expected shape (M, {per}) or (M*{per},), got {a.shape}")
    if a.size == 0:
        _fail(fn, arg, "is empty")
    if a.size % per:
        _fail(fn, arg, f"{a.size} indices is not a multiple of {per}")
    neg = a < 0 if a.dtype.kind == "i" else np.zeros(a.shape, bool)
    if neg.any():
        i = int(np.argmax(neg))
        _fail(fn, arg, f"negative index {int(a[i])} (in {what} {i // per} of {a.size // per})")
    big = a >= n_vertices
    if big.any():
        i = int(np.argmax(big))
        _fail(fn, arg, f"index {int(a[i])} out of range for {n_vertices} vertices "
                       f"(in {what} {i // per} of {a.size // per})")
    return np.ascontiguousarray(a, dtype=np.uint32)


def unit_normals(fn: str, value, n: int, arg: str = "normals") -> np.ndarray:
    """(N, 3) normals, normalised; a zero-length normal is refused (it has no direction to shade with)."""
    v = float_rows(fn, arg, value, 3, n=n).astype(np.float64)
    length = np.linalg.norm(v, axis=1)
    zero = ~(length > 0)
    if zero.any():
        _fail(fn, arg, f"zero-length normal (first at row {int(np.argmax(zero))})")
    return (v / length[:, None]).astype(np.float32)


def vertex_colors(fn: str, value, n: int, arg: str = "colors") -> np.ndarray:
    """(N, 3|4) colours -> (N, 4) float32 linear RGBA.

    Floats are linear values in [0, 1] (glTF COLOR_0); uint8 are 8-bit sRGB-encoded colours (as in
    images, PLY files and trimesh), decoded to linear; alpha is linear either way.
    """
    a = numeric_array(fn, arg, value)
    if a.dtype.kind in "iu" and a.dtype != np.uint8:
        _fail(fn, arg, f"integer colours must be uint8 (sRGB 0..255), got dtype {a.dtype}; "
                       "pass floats for linear [0, 1]")
    if a.dtype == np.uint8:
        c = float_rows(fn, arg, a, (3, 4), n=n).astype(np.float64) / 255.0
        c[:, :3] = srgb_to_linear(c[:, :3])
    else:
        c = float_rows(fn, arg, a, (3, 4), n=n, lo=0.0, hi=1.0).astype(np.float64)
    if c.shape[1] == 3:
        c = np.c_[c, np.ones(len(c))]
    return c.astype(np.float32)


def image_rgba8(fn: str, arg: str, value) -> np.ndarray:
    """An image as (H, W) or (H, W, 1..4) uint8 / uint16 / float in [0, 1] -> (H, W, 4) uint8."""
    from .gltf.images import to_rgba8

    a = numeric_array(fn, arg, value)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 2, 3, 4) or a.shape[0] == 0 or a.shape[1] == 0:
        _fail(fn, arg, f"expected an image of shape (H, W) or (H, W, 1..4), got {np.shape(value)}")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        _fail(fn, arg, "image contains NaN or Inf")
    if a.dtype.kind in "iu" and a.dtype not in (np.uint8, np.uint16):
        _fail(fn, arg, f"integer images must be uint8 or uint16, got dtype {a.dtype}")
    return to_rgba8(a)


def _number(fn, arg, v, lo=None, hi=None) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not np.isfinite(float(v)):
        _fail(fn, arg, f"expected a finite number, got {v!r}")
    v = float(v)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        _fail(fn, arg, f"{v} is outside [{lo}, {'inf' if hi is None else hi}]")
    return v


def _factor(fn, arg, v, n) -> tuple:
    a = float_rows(fn, arg, np.asarray(v).reshape(1, -1) if np.ndim(v) == 1 else v, n)
    return tuple(float(x) for x in a[0])


def material(fn: str, value, n_images: int, has_uv0: bool, has_uv1: bool, arg: str = "material") -> Material:
    """A Material, a dict of Material fields (over :func:`plain_material`), or None (stays None) -> a checked copy.

    Factors are checked against the glTF 2.0 ranges (base colour, metallic, roughness in [0, 1],
    emissive >= 0, alphaMode one of OPAQUE/MASK/BLEND, alphaCutoff >= 0), texture references
    against the images given and the texture coordinates present.
    """
    if value is None:
        return None
    if isinstance(value, dict):
        unknown = sorted(set(value) - set(vars(Material())))
        if unknown:
            _fail(fn, arg, f"unknown Material fields {unknown}")
        value = Material(**{**vars(plain_material(name=value.get("name", "material"))), **value})
    if not isinstance(value, Material):
        _fail(fn, arg, f"expected a benzin Material or a dict of its fields, got {type(value).__name__}")
    m = Material(**vars(value))
    m.base_color_factor = _factor(fn, f"{arg}.base_color_factor", m.base_color_factor, 4)
    if any(not 0.0 <= c <= 1.0 for c in m.base_color_factor):
        _fail(fn, f"{arg}.base_color_factor", f"components must be in [0, 1], got {m.base_color_factor}")
    m.emissive_factor = _factor(fn, f"{arg}.emissive_factor", m.emissive_factor, 3)
    if any(c < 0 for c in m.emissive_factor):
        _fail(fn, f"{arg}.emissive_factor", f"components must be >= 0, got {m.emissive_factor}")
    m.metallic_factor = _number(fn, f"{arg}.metallic_factor", m.metallic_factor, 0.0, 1.0)
    m.roughness_factor = _number(fn, f"{arg}.roughness_factor", m.roughness_factor, 0.0, 1.0)
    m.emissive_strength = _number(fn, f"{arg}.emissive_strength", m.emissive_strength, 0.0)
    m.alpha_cutoff = _number(fn, f"{arg}.alpha_cutoff", m.alpha_cutoff, 0.0)
    if m.alpha_mode not in ALPHA_MODES:
        _fail(fn, f"{arg}.alpha_mode", f"expected one of {', '.join(ALPHA_MODES)}, got {m.alpha_mode!r}")
    for slot, ref in m.textures():
        where = f"{arg}.{slot}_texture"
        if not isinstance(ref, TextureRef):
            _fail(fn, where, f"expected a TextureRef, got {type(ref).__name__}")
        if isinstance(ref.image, bool) or not isinstance(ref.image, numbers.Integral) or not 0 <= ref.image < n_images:
            _fail(fn, where, f"image {ref.image!r} does not exist ({n_images} images given)")
        if ref.texcoord not in (0, 1):
            _fail(fn, where, f"texcoord must be 0 or 1, got {ref.texcoord!r}")
        if not (has_uv0 if ref.texcoord == 0 else has_uv1):
            _fail(fn, where, f"uses texture coordinates {ref.texcoord} but none were given (uvs=)")
    return m
