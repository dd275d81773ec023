"""OBJ / PLY / STL / OFF (anything trimesh reads) -> the same Model structures as glTF.

Each trimesh geometry becomes one Mesh with one Primitive, placed by trimesh's scene graph.
Vertex normals come from trimesh (it computes them when the file has none); UVs and vertex colours
are kept when present; the material is trimesh's PBR material (base colour, metallic, roughness,
base colour image) or simple material (diffuse colour, image), else the default material.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import AssetError
from .gltf.images import to_rgba8
from .model import Image, Material, Mesh, MeshInstance, Model, Node, Primitive, TextureRef

MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".off")


def _material(tm_mat, model: Model, name: str) -> int:
    """Append a Material for trimesh's material (if it carries anything) and return its index."""
    if tm_mat is None:
        return -1
    mat = Material(name=getattr(tm_mat, "name", None) or name, metallic_factor=0.0, roughness_factor=1.0)
    image = None
    color = getattr(tm_mat, "baseColorFactor", None)
    if color is not None or hasattr(tm_mat, "metallicFactor"):
        image = getattr(tm_mat, "baseColorTexture", None)
        mf, rf = getattr(tm_mat, "metallicFactor", None), getattr(tm_mat, "roughnessFactor", None)
        mat.metallic_factor = 0.0 if mf is None else float(mf)
        mat.roughness_factor = 1.0 if rf is None else float(rf)
    else:
        color = getattr(tm_mat, "diffuse", None)
        image = getattr(tm_mat, "image", None)
    if color is not None:
        c = np.asarray(color, dtype=np.float64).reshape(-1)
        if c.max() > 1.0:  # trimesh stores uint8 colours
            c = c / 255.0
        if c.size == 3:
            c = np.r_[c, 1.0]
        # file colours are sRGB-encoded; glTF factors are linear (sRGB EOTF, IEC 61966-2-1)
        rgb = np.where(c[:3] <= 0.04045, c[:3] / 12.92, ((c[:3] + 0.055) / 1.055) ** 2.4)
        mat.base_color_factor = tuple(float(x) for x in np.r_[rgb, c[3]])
    if image is not None:
        model.images.append(Image(name=f"{name}_basecolor", pixels=to_rgba8(np.asarray(image.convert("RGBA"))), source=model.path))
        mat.base_color_texture = TextureRef(image=len(model.images) - 1)
    model.materials.append(mat)
    return len(model.materials) - 1


def _primitive(geom, model: Model, name: str) -> Primitive:
    pos = np.asarray(geom.vertices, dtype=np.float32)
    faces = np.asarray(geom.faces, dtype=np.int64)
    if len(faces) == 0:
        raise AssetError(model.path, name, "geometry has no triangles")
    if not np.all(np.isfinite(pos)):
        raise AssetError(model.path, name, "vertex positions contain NaN/Inf")
    prim = Primitive(positions=pos, indices=faces.reshape(-1).astype(np.uint32), normals=np.asarray(geom.vertex_normals, dtype=np.float32))
    visual = getattr(geom, "visual", None)
    kind = getattr(visual, "kind", None)
    if kind == "texture":
        uv = getattr(visual, "uv", None)
        if uv is not None and len(uv) == len(pos):
            uv = np.asarray(uv, dtype=np.float32).copy()
            uv[:, 1] = 1.0 - uv[:, 1]  # OBJ's v points up; glTF's (and benzin's) points down
            prim.texcoord0 = uv
        prim.material = _material(getattr(visual, "material", None), model, name)
    elif kind == "vertex":
        vc = np.asarray(visual.vertex_colors, dtype=np.float32)[:, :4] / 255.0
        prim.colors = np.where(vc <= 0.04045, vc / 12.92, ((vc + 0.055) / 1.055) ** 2.4).astype(np.float32)
        prim.colors[:, 3] = vc[:, 3]
    elif kind == "face":
        pass  # per-face colours would need un-welding; the default material is used instead
    return prim


def load_mesh_file(path, progress=None) -> Model:
    path = Path(path)
    if progress:
        progress(0.0, "reading")
    try:
        import trimesh

        scene = trimesh.load(str(path), force="scene", process=False)
    except AssetError:
        raise
    except Exception as exc:  # trimesh raises many unrelated types for bad input
        raise AssetError(path, None, f"trimesh could not read it: {type(exc).__name__}: {exc}") from None
    model = Model(path=str(path))
    try:
        names = list(scene.geometry.keys())
        if not names:
            raise AssetError(path, None, "file contains no mesh geometry")
        index = {}
        for gi, name in enumerate(names):
            geom = scene.geometry[name]
            if not hasattr(geom, "faces"):
                continue  # point clouds / paths
            index[name] = len(model.meshes)
            model.meshes.append(Mesh(name=str(name), primitives=[_primitive(geom, model, str(name))]))
            if progress:
                progress(0.9 * (gi + 1) / len(names), "meshes")
        if not model.meshes:
            raise AssetError(path, None, "file contains no triangle meshes")
        for node_name in scene.graph.nodes_geometry:
            world, gname = scene.graph[node_name]
            if gname not in index:
                continue
            w = np.asarray(world, dtype=np.float64)
            model.nodes.append(Node(name=str(node_name), parent=-1, local=w, world=w, mesh=index[gname]))
            model.instances.append(MeshInstance(mesh=index[gname], world=w, node=len(model.nodes) - 1))
    except AssetError:
        raise
    except Exception as exc:
        raise AssetError(path, None, f"unexpected {type(exc).__name__}: {exc}") from exc
    model.scenes = ["scene0"]
    if progress:
        progress(1.0, "done")
    return model
