"""numpy arrays -> Model: triangle meshes, point clouds and line sets, checked as strictly as a file.

Conventions (those of :mod:`benzin.scene.model`, i.e. glTF's):

- positions in metres, +Y up, counter-clockwise front faces;
- ``uvs`` have their origin at the image's top-left, v growing downwards (glTF); OpenGL/trimesh-style
  UVs (origin bottom-left) need ``v = 1 - v``;
- ``colors``: floats are linear RGBA in [0, 1]; uint8 are sRGB-encoded 0..255 (decoded to linear);
- images (``texture=``, ``images=``) are (H, W) or (H, W, 1..4) uint8 / uint16 / float in [0, 1],
  row 0 at the top; base colour and emissive images are sRGB, the others linear (glTF);
- ``material``: a :class:`~benzin.scene.model.Material`, a dict of its fields (the others as in
  :func:`~benzin.scene.model.plain_material`), or None for the plain white dielectric (unlit for points
  and lines).

Each function returns a Model with one mesh, one primitive and one identity instance. Bad input is
one :class:`~benzin.errors.ConfigError` naming the function and the argument; nothing is built.
"""

from __future__ import annotations

import numbers

import numpy as np

from ..errors import ConfigError
from . import array_checks as chk
from .model import MODE_LINES, MODE_POINTS, MODE_TRIANGLES, Image, Material, Primitive, TextureRef, plain_material
from .primitives import model_from_primitives
from .tangents import generate_tangents
from .topology import flat_normals, loop_to_lines, smooth_normals, strip_to_lines

LINE_TOPOLOGIES = ("lines", "line_strip", "line_loop")


def _images(fn, texture, images):
    out = [chk.image_rgba8(fn, f"images[{i}]", im) for i, im in enumerate(images or [])]
    if texture is not None:
        out.append(chk.image_rgba8(fn, "texture", texture))
    return out


def _size(fn, arg, v) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (np.isfinite(float(v)) and float(v) > 0):
        raise ConfigError(f"{fn}: {arg}: expected a positive number of pixels, got {v!r}")
    return float(v)


def _name(fn, name) -> str:
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{fn}: name: expected a non-empty string, got {name!r}")
    return name


def _with_texture(fn, material, image_index, name):
    """``material`` (None, dict or Material) with ``texture=`` as its base colour texture."""
    ref = TextureRef(image=image_index)
    if material is None:
        material = {"name": f"{name}_material"}
    if isinstance(material, dict):
        material, existing = dict(material), material.get("base_color_texture")
        material["base_color_texture"] = ref
    elif isinstance(material, Material):
        material, existing = Material(**vars(material)), material.base_color_texture
        material.base_color_texture = ref
    else:
        return material  # refused with its own message by chk.material
    if existing is not None:
        raise ConfigError(f"{fn}: texture: the material already has a base colour texture")
    return material


def _model(fn, name, prim, material, pixels, unlit_default):
    mat = chk.material(fn, material, len(pixels), prim.texcoord0 is not None, prim.texcoord1 is not None)
    if mat is None:
        mat = plain_material(name=f"{name}_material", unlit=unlit_default)
    prim.material = 0
    model = model_from_primitives([prim], [mat], name=name)
    model.images = [Image(name=f"{name}_image{i}", pixels=p, source=f"<{fn}>") for i, p in enumerate(pixels)]
    return model


def mesh_from_arrays(positions, indices=None, normals=None, uvs=None, colors=None, material=None, *,
                     texture=None, images=None, name: str = "mesh"):
    """A triangle mesh from arrays -> :class:`~benzin.scene.model.Model`.

    ``positions`` (N, 3); ``indices`` (M, 3) or (3M,) integers in [0, N), default 0..N-1 (N a
    multiple of 3); ``normals`` (N, 3), ``None`` for area-weighted smooth normals, or ``"flat"`` for
    one normal per triangle (vertices are un-welded); ``uvs`` (N, 2); ``colors`` (N, 3|4);
    ``texture`` a base colour image (it becomes the material's base colour texture); ``images`` a
    list of images the material's :class:`~benzin.scene.model.TextureRef` indices point into.
    Tangents are generated (as for glTF files) when the material has a normal map.
    """
    fn = "mesh_from_arrays"
    _name(fn, name)
    pos = chk.positions(fn, positions)
    n = len(pos)
    if indices is None:
        if n % 3:
            raise ConfigError(f"{fn}: indices: not given, so positions must hold whole triangles, but it has {n} rows")
        idx = np.arange(n, dtype=np.uint32)
    else:
        idx = chk.indices(fn, indices, n, 3)
    uv = None if uvs is None else chk.float_rows(fn, "uvs", uvs, 2, n=n)
    col = None if colors is None else chk.vertex_colors(fn, colors, n)
    if isinstance(normals, str):
        if normals != "flat":
            raise ConfigError(f"{fn}: normals: expected an (N, 3) array, None or 'flat', got {normals!r}")
        # one vertex per triangle corner
        pos, uv, col = pos[idx], None if uv is None else uv[idx], None if col is None else col[idx]
        idx = np.arange(len(idx), dtype=np.uint32)
        nrm = flat_normals(pos, idx)
    elif normals is None:
        nrm = smooth_normals(pos, idx)
    else:
        nrm = chk.unit_normals(fn, normals, n)
    pixels = _images(fn, texture, images)
    if texture is not None:
        if uv is None:
            raise ConfigError(f"{fn}: texture: a texture needs uvs")
        material = _with_texture(fn, material, len(pixels) - 1, name)
    prim = Primitive(positions=pos, indices=idx, normals=nrm, texcoord0=uv, colors=col, mode=MODE_TRIANGLES)
    model = _model(fn, name, prim, material, pixels, unlit_default=False)
    mat = model.materials[0]
    if mat.normal_texture is not None and len(idx):
        prim.tangents = generate_tangents(prim.positions, prim.normals, prim.texcoord0, prim.indices)
        model.tangents_generated = 1
    return model


def points_from_arrays(positions, colors=None, size: float = 1.0, normals=None, material=None, *, name: str = "points"):
    """A point cloud -> Model with one ``"points"`` primitive.

    ``positions`` (N, 3); ``colors`` (N, 3|4); ``size`` the on-screen point diameter in pixels;
    ``normals`` (N, 3) optional: with normals the points are lit like surfaces, without (and with the
    default material, which is unlit) they show their colour.
    """
    fn = "points_from_arrays"
    _name(fn, name)
    pos = chk.positions(fn, positions)
    n = len(pos)
    prim = Primitive(
        positions=pos, indices=np.arange(n, dtype=np.uint32), mode=MODE_POINTS, size=_size(fn, "size", size),
        normals=None if normals is None else chk.unit_normals(fn, normals, n),
        colors=None if colors is None else chk.vertex_colors(fn, colors, n),
    )
    return _model(fn, name, prim, material, [], unlit_default=normals is None)


def lines_from_arrays(positions, indices=None, topology: str = "lines", colors=None, width: float = 1.0,
                      material=None, *, name: str = "lines"):
    """A line set -> Model with one ``"lines"`` primitive (a list of segments, 2 indices each).

    ``topology`` says how ``indices`` (default 0..N-1) connect the vertices, as glTF's modes do:
    ``"lines"`` pairs ((M, 2) or (2M,)), ``"line_strip"`` a polyline through the indices in order,
    ``"line_loop"`` the same, closed. Strips and loops are converted to segment lists.
    ``width`` is the on-screen line width in pixels.
    """
    fn = "lines_from_arrays"
    _name(fn, name)
    if topology not in LINE_TOPOLOGIES:
        raise ConfigError(f"{fn}: topology: expected one of {', '.join(LINE_TOPOLOGIES)}, got {topology!r}")
    pos = chk.positions(fn, positions)
    n = len(pos)
    if topology == "lines":
        if indices is None and n % 2:
            raise ConfigError(f"{fn}: indices: not given, so positions must hold whole segments, but it has {n} rows")
        idx = np.arange(n, dtype=np.uint32) if indices is None else chk.indices(fn, indices, n, 2)
    else:
        seq = np.arange(n, dtype=np.uint32) if indices is None else chk.indices(fn, indices, n, 1)
        if len(seq) < 2:
            raise ConfigError(f"{fn}: indices: a {topology} needs at least 2 vertices, got {len(seq)}")
        idx = strip_to_lines(seq) if topology == "line_strip" else loop_to_lines(seq)
    prim = Primitive(
        positions=pos, indices=idx, mode=MODE_LINES, size=_size(fn, "width", width),
        colors=None if colors is None else chk.vertex_colors(fn, colors, n),
    )
    return _model(fn, name, prim, material, [], unlit_default=True)
