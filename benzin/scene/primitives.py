"""Procedural meshes for analytic tests and the default scene.

UV convention is glTF's (origin top-left, v grows downwards). Tangents follow benzin.scene.tangents
(w = +1 for these unmirrored layouts). All faces wind counter-clockwise seen from outside.
"""

from __future__ import annotations

import numpy as np

from .model import Material, Mesh, MeshInstance, Model, Node, Primitive
from .tangents import generate_tangents


def uv_sphere(radius: float = 1.0, rings: int = 32, segments: int = 64, material: int = -1) -> Primitive:
    """Sphere with exact analytic normals, UVs and tangents.

    theta = pi * v (0 at the +Y pole), phi = 2 pi * u;
    P = r (sin θ cos φ, cos θ, -sin θ sin φ), N = P / r, T = dP/dφ normalised = (-sin φ, 0, -cos φ).
    With v increasing downwards, the normal-map "up" direction -dP/dv points north, and
    cross(N, T) also points north, so w = +1. The seam column (u = 0 and 1) is duplicated;
    pole rows are kept as rings of coincident vertices so that UVs stay continuous.
    """
    if rings < 2 or segments < 3 or radius <= 0:
        raise ValueError("uv_sphere needs rings >= 2, segments >= 3, radius > 0")
    v = np.linspace(0.0, 1.0, rings + 1)
    u = np.linspace(0.0, 1.0, segments + 1)
    uu, vv = np.meshgrid(u, v)  # (rings+1, segments+1)
    theta, phi = np.pi * vv, 2 * np.pi * uu
    n = np.stack([np.sin(theta) * np.cos(phi), np.cos(theta), -np.sin(theta) * np.sin(phi)], axis=-1).reshape(-1, 3)
    t = np.stack([-np.sin(phi), np.zeros_like(phi), -np.cos(phi)], axis=-1).reshape(-1, 3)
    cols = segments + 1
    r_i, s_i = np.meshgrid(np.arange(rings), np.arange(segments), indexing="ij")
    a = (r_i * cols + s_i).reshape(-1)
    b = a + cols  # the vertex below a
    tris = np.concatenate([np.stack([a, b, a + 1], 1), np.stack([a + 1, b, b + 1], 1)])
    # drop the zero-area triangles at the poles
    keep = np.ones(len(tris), bool)
    na = len(a)
    keep[:na] = (a // cols) != 0  # first triangle of each quad collapses on the top ring
    keep[na:] = (b // cols) != rings  # second collapses on the bottom ring
    tris = tris[keep]
    return Primitive(
        positions=(n * radius).astype(np.float32),
        indices=tris.reshape(-1).astype(np.uint32),
        normals=n.astype(np.float32),
        tangents=np.c_[t, np.ones(len(t))].astype(np.float32),
        texcoord0=np.stack([uu, vv], -1).reshape(-1, 2).astype(np.float32),
        material=material,
    )


def _face(center, u_axis, v_axis, half, material):
    """A square face; u_axis/v_axis are the directions of +u and +v (v downwards on the face)."""
    c, ua, va = (np.asarray(x, dtype=np.float64) for x in (center, u_axis, v_axis))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float64)
    pos = c + ((uv[:, :1] - 0.5) * ua + (uv[:, 1:] - 0.5) * va) * 2 * half
    normal = np.cross(va, ua)  # v down, u right: the face looks along v × u
    normal /= np.linalg.norm(normal)
    idx = np.array([0, 3, 1, 1, 3, 2], dtype=np.uint32)  # CCW around `normal`
    nrm = np.tile(normal, (4, 1))
    return Primitive(
        positions=pos.astype(np.float32), indices=idx, normals=nrm.astype(np.float32),
        tangents=generate_tangents(pos, nrm, uv, idx), texcoord0=uv.astype(np.float32), material=material,
    )


def quad(size: float = 1.0, plane: str = "xz", material: int = -1) -> Primitive:
    """A size x size square centred at the origin.

    ``plane="xz"``: lies at y = 0 facing +Y, u along +X, v along +Z (a floor).
    ``plane="xy"``: lies at z = 0 facing +Z, u along +X, v along -Y (a wall; the image appears upright).
    """
    if plane == "xz":
        return _face((0, 0, 0), (1, 0, 0), (0, 0, 1), size / 2, material)
    if plane == "xy":
        return _face((0, 0, 0), (1, 0, 0), (0, -1, 0), size / 2, material)
    raise ValueError(f"plane must be 'xz' or 'xy', got {plane!r}")


def cube(size: float = 1.0, material: int = -1) -> Primitive:
    """An axis-aligned cube centred at the origin: 24 vertices (4 per face), flat normals."""
    h = size / 2
    faces = [  # (centre, u axis, v axis)
        ((h, 0, 0), (0, 0, -1), (0, -1, 0)),
        ((-h, 0, 0), (0, 0, 1), (0, -1, 0)),
        ((0, h, 0), (1, 0, 0), (0, 0, 1)),
        ((0, -h, 0), (1, 0, 0), (0, 0, -1)),
        ((0, 0, h), (1, 0, 0), (0, -1, 0)),
        ((0, 0, -h), (-1, 0, 0), (0, -1, 0)),
    ]
    parts = [_face(c, u, v, h, material) for c, u, v in faces]
    out = Primitive(
        positions=np.concatenate([p.positions for p in parts]),
        indices=np.concatenate([p.indices + 4 * i for i, p in enumerate(parts)]).astype(np.uint32),
        normals=np.concatenate([p.normals for p in parts]),
        tangents=np.concatenate([p.tangents for p in parts]),
        texcoord0=np.concatenate([p.texcoord0 for p in parts]),
        material=material,
    )
    return out


def model_from_primitives(primitives, materials=None, name: str = "procedural") -> Model:
    """Wrap primitives as one mesh with one identity instance."""
    m = Model(path=f"<{name}>", meshes=[Mesh(name=name, primitives=list(primitives))], materials=list(materials or []))
    m.nodes = [Node(name=name, parent=-1, local=np.eye(4), world=np.eye(4), mesh=0)]
    m.instances = [MeshInstance(mesh=0, world=np.eye(4), node=0)]
    m.scenes = ["scene0"]
    return m


def sphere_grid_model(rows: int = 7, cols: int = 7, spacing: float = 2.5, radius: float = 1.0,
                      base_color=(1.0, 1.0, 1.0, 1.0)) -> Model:
    """The material-sphere grid: metallic = col/(cols-1) along +X, roughness = row/(rows-1) along +Y.

    One shared sphere mesh per material (primitives are drawn with their own material), one
    instance per grid cell, centred on the origin in the XY plane.
    """
    if rows < 1 or cols < 1:
        raise ValueError("sphere_grid_model needs rows, cols >= 1")
    model = Model(path="<sphere-grid>", scenes=["scene0"])
    base = uv_sphere(radius, 32, 64)
    for r in range(rows):
        for c in range(cols):
            metallic = c / (cols - 1) if cols > 1 else 0.0
            rough = r / (rows - 1) if rows > 1 else 0.5
            mi = len(model.materials)
            model.materials.append(Material(name=f"m{metallic:.2f}_r{rough:.2f}", base_color_factor=tuple(base_color),
                                            metallic_factor=metallic, roughness_factor=rough))
            prim = Primitive(positions=base.positions, indices=base.indices, normals=base.normals,
                             tangents=base.tangents, texcoord0=base.texcoord0, material=mi)
            model.meshes.append(Mesh(name=f"sphere_{r}_{c}", primitives=[prim]))
            w = np.eye(4)
            w[:3, 3] = ((c - (cols - 1) / 2) * spacing, (r - (rows - 1) / 2) * spacing, 0.0)
            model.nodes.append(Node(name=f"sphere_{r}_{c}", parent=-1, local=w, world=w, mesh=mi))
            model.instances.append(MeshInstance(mesh=mi, world=w, node=len(model.nodes) - 1))
    return model
