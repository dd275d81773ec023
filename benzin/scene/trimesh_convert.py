"""trimesh objects -> Model: ``Trimesh``, ``PointCloud``, ``Path3D`` and ``Scene`` (with its graph).

Used by :func:`model_from_trimesh` (Python objects) and by ``mesh_import`` (OBJ/PLY/STL/OFF files).
Each geometry becomes one Mesh with one Primitive; every node of the scene graph that shows a
geometry becomes one MeshInstance with the node's world transform (shared geometry stays shared).

- ``Trimesh`` -> triangles. Normals: the file's vertex normals when trimesh loaded some, else
  area-weighted smooth normals computed here (trimesh's own need scipy and are angle-weighted).
  Visuals: ``TextureVisuals`` -> UVs (v flipped: trimesh's origin is bottom-left, glTF's top-left)
  and the material; ``ColorVisuals`` vertex colours -> COLOR_0, face colours -> vertices un-welded
  so each triangle keeps its colour. 8-bit colours are sRGB-encoded and decoded to linear.
- ``PBRMaterial`` -> every factor and texture glTF has (factors are linear, as in glTF; missing
  metallic/roughness give 0 and 1, the usual meaning for OBJ/MTL); ``SimpleMaterial`` -> base colour
  from ``diffuse`` (sRGB) and ``image``, metallic 0, roughness 1; no material -> ``plain_material``.
- ``PointCloud`` -> points with its colours; ``Path3D`` -> lines (each entity discretised, closed
  entities closed), entity colours per vertex. Points and lines get an unlit material.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from . import array_checks as chk
from .model import MODE_LINES, MODE_POINTS, Image, Material, Mesh, MeshInstance, Model, Node
from .model import Primitive, TextureRef, plain_material
from .tangents import generate_tangents
from .topology import smooth_normals, strip_to_lines


def _trimesh():
    import trimesh  # a hard dependency, imported late so that `import benzin.scene` stays fast

    return trimesh


class _Converter:
    """Builds one Model; materials and images are shared by identity of the trimesh objects."""

    def __init__(self, model: Model):
        self.model = model
        self._materials = {}  # id(trimesh material) -> index
        self._images = {}  # id(PIL image) -> index
        self._keep = []  # the keyed objects, so their ids stay unique while converting

    # -- materials ----------------------------------------------------------------------------
    def image(self, where, pil) -> int:
        if id(pil) not in self._images:
            try:
                pixels = np.asarray(pil.convert("RGBA"))
            except Exception as exc:  # PIL raises many types for odd modes
                msg = f"{where}: texture image could not be converted: {type(exc).__name__}: {exc}"
                raise ConfigError(msg) from None
            self._keep.append(pil)
            rgba = chk.image_rgba8(where, "image", pixels)
            self.model.images.append(Image(name=f"{where} image", pixels=rgba, source=self.model.path))
            self._images[id(pil)] = len(self.model.images) - 1
        return self._images[id(pil)]

    def material(self, where, tm_mat, unlit=False) -> int:
        key = (id(tm_mat), unlit)
        if key not in self._materials:
            self._keep.append(tm_mat)
            self.model.materials.append(self._convert_material(where, tm_mat, unlit))
            self._materials[key] = len(self.model.materials) - 1
        return self._materials[key]

    def _texture(self, where, pil, scale=1.0):
        return None if pil is None else TextureRef(image=self.image(where, pil), scale=scale)

    def _convert_material(self, where, tm_mat, unlit) -> Material:
        from trimesh.visual.material import MultiMaterial, PBRMaterial, SimpleMaterial

        if isinstance(tm_mat, MultiMaterial):
            tm_mat = tm_mat.materials[0] if tm_mat.materials else None
        name = getattr(tm_mat, "name", None) or f"{where} material"
        if isinstance(tm_mat, PBRMaterial):
            m = Material(name=str(name), metallic_factor=0.0, roughness_factor=1.0, unlit=unlit)
            if tm_mat.baseColorFactor is not None:
                m.base_color_factor = tuple(float(x) for x in np.asarray(tm_mat.baseColorFactor, np.float64) / 255.0)
            if tm_mat.metallicFactor is not None:
                m.metallic_factor = float(tm_mat.metallicFactor)
            if tm_mat.roughnessFactor is not None:
                m.roughness_factor = float(tm_mat.roughnessFactor)
            if tm_mat.emissiveFactor is not None:
                m.emissive_factor = tuple(float(x) for x in tm_mat.emissiveFactor)
            m.base_color_texture = self._texture(where, tm_mat.baseColorTexture)
            m.metallic_roughness_texture = self._texture(where, tm_mat.metallicRoughnessTexture)
            m.normal_texture = self._texture(where, tm_mat.normalTexture)
            m.occlusion_texture = self._texture(where, tm_mat.occlusionTexture)
            m.emissive_texture = self._texture(where, tm_mat.emissiveTexture)
            m.alpha_mode = tm_mat.alphaMode or "OPAQUE"
            if tm_mat.alphaCutoff is not None:
                m.alpha_cutoff = float(tm_mat.alphaCutoff)
            m.double_sided = bool(tm_mat.doubleSided)
        elif isinstance(tm_mat, SimpleMaterial):
            m = Material(name=str(name), metallic_factor=0.0, roughness_factor=1.0, unlit=unlit)
            c = np.asarray(tm_mat.diffuse, np.float64).reshape(-1) / 255.0  # trimesh stores uint8 RGBA
            m.base_color_factor = tuple(float(x) for x in np.r_[chk.srgb_to_linear(c[:3]), c[3]])
            m.base_color_texture = self._texture(where, getattr(tm_mat, "image", None))
        else:
            m = plain_material(name=str(name), unlit=unlit)
        # the same ranges as any Material handed to benzin (a trimesh material may hold anything)
        return chk.material(where, m, len(self.model.images), True, False)

    # -- geometry -----------------------------------------------------------------------------
    def mesh(self, where, geom) -> Primitive:
        pos = chk.positions(where, geom.vertices, "vertices")
        idx = chk.indices(where, geom.faces, len(pos), 3, "faces")
        nrm = self._normals(where, geom, pos, idx)
        visual = getattr(geom, "visual", None)
        kind = getattr(visual, "kind", None)
        uv = col = None
        material = -1
        if kind == "texture":
            tuv = getattr(visual, "uv", None)
            if tuv is not None and len(tuv) == len(pos):
                uv = chk.float_rows(where, "uv", tuv, 2, n=len(pos)).copy()
                uv[:, 1] = 1.0 - uv[:, 1]
            material = self.material(where, getattr(visual, "material", None))
        elif kind == "vertex":
            col = chk.vertex_colors(where, np.asarray(visual.vertex_colors)[:, :4], len(pos), "vertex_colors")
        elif kind == "face":
            fc = chk.vertex_colors(where, np.asarray(visual.face_colors)[:, :4], len(idx) // 3, "face_colors")
            pos, nrm = pos[idx], nrm[idx]  # one vertex per corner, so each triangle keeps its own colour
            col = np.repeat(fc, 3, axis=0)
            idx = np.arange(len(idx), dtype=np.uint32)
        if material < 0:
            material = self.material(where, None)
        prim = Primitive(positions=pos, indices=idx, normals=nrm, texcoord0=uv, colors=col, material=material)
        mat = self.model.materials[material]
        if mat.normal_texture is not None:
            if uv is None:
                self.model.warnings.append(f"{where}: a normal map but no texture coordinates; no tangents")
            else:
                prim.tangents = generate_tangents(pos, nrm, uv, idx)
                self.model.tangents_generated += 1
        if mat.textures() and uv is None:
            self.model.warnings.append(f"{where}: textures but no texture coordinates; textures show one texel")
        return prim

    @staticmethod
    def _normals(where, geom, pos, idx):
        computed = smooth_normals(pos, idx)
        cache = getattr(geom, "_cache", None)
        # trimesh keeps normals read from the file in its cache; reading `vertex_normals` otherwise
        # would compute angle-weighted ones through scipy.sparse (a logged traceback without scipy)
        if cache is None or "vertex_normals" not in cache:
            return computed
        given = np.asarray(geom.vertex_normals, dtype=np.float64)
        if given.shape != pos.shape:
            return computed
        length = np.linalg.norm(given, axis=1)
        ok = np.isfinite(length) & (length > 0)
        return np.where(ok[:, None], given / np.where(ok, length, 1.0)[:, None], computed).astype(np.float32)

    def points(self, where, geom) -> Primitive:
        pos = chk.positions(where, geom.vertices, "vertices")
        colors = getattr(geom, "colors", None)
        col = None
        if colors is not None and len(colors) == len(pos) and len(pos):
            col = chk.vertex_colors(where, np.asarray(colors)[:, :4], len(pos), "colors")
        return Primitive(positions=pos, indices=np.arange(len(pos), dtype=np.uint32), colors=col,
                         material=self.material(where, None, unlit=True), mode=MODE_POINTS)

    def path(self, where, geom) -> Primitive:
        vertices = chk.positions(where, geom.vertices, "vertices")
        colors = getattr(geom, "colors", None)
        parts, idx, cols, base = [], [], [], 0
        for i, entity in enumerate(geom.entities):
            pts = np.asarray(entity.discrete(vertices.astype(np.float64), scale=geom.scale), np.float64)
            if len(pts) < 2:
                continue
            parts.append(pts)
            idx.append(strip_to_lines(np.arange(len(pts))) + base)  # a closed entity repeats its first point
            if colors is not None and len(colors) == len(geom.entities):
                cols.append(np.repeat(np.asarray(colors[i])[None, :4], len(pts), axis=0))
            base += len(pts)
        if not parts:
            raise ConfigError(f"{where}: path has no segments")
        pos = chk.positions(where, np.concatenate(parts), "vertices")
        col = chk.vertex_colors(where, np.concatenate(cols).astype(np.uint8), len(pos), "colors") if cols else None
        return Primitive(positions=pos, indices=np.concatenate(idx).astype(np.uint32), colors=col,
                         material=self.material(where, None, unlit=True), mode=MODE_LINES)


def convert_scene(scene, model: Model) -> Model:
    """Fill ``model`` from a ``trimesh.Scene``; errors are ConfigErrors naming the geometry."""
    tm = _trimesh()
    conv = _Converter(model)
    index = {}
    for name, geom in scene.geometry.items():
        where = f"geometry {str(name)!r}"
        if isinstance(geom, tm.Trimesh):
            prim = conv.mesh(where, geom)
        elif isinstance(geom, tm.PointCloud):
            prim = conv.points(where, geom)
        elif isinstance(geom, tm.path.Path3D):
            prim = conv.path(where, geom)
        else:
            model.warnings.append(f"{where}: {type(geom).__name__} is not a mesh, point cloud or 3D path; ignored")
            continue
        index[name] = len(model.meshes)
        model.meshes.append(Mesh(name=str(name), primitives=[prim]))
    if not model.meshes:
        raise ConfigError("contains no mesh, point cloud or 3D path geometry")
    for node_name in scene.graph.nodes_geometry:
        world, gname = scene.graph[node_name]
        if gname not in index:
            continue
        w = np.asarray(world, dtype=np.float64).reshape(4, 4)
        if not np.all(np.isfinite(w)):
            raise ConfigError(f"node {str(node_name)!r}: transform contains NaN or Inf")
        model.nodes.append(Node(name=str(node_name), parent=-1, local=w, world=w, mesh=index[gname]))
        model.instances.append(MeshInstance(mesh=index[gname], world=w, node=len(model.nodes) - 1))
    model.scenes = ["scene0"]
    return model


def model_from_trimesh(obj, name: str | None = None) -> Model:
    """A ``trimesh.Trimesh``, ``PointCloud``, ``Path3D`` or ``Scene`` -> :class:`~benzin.scene.model.Model`.

    A single geometry becomes a model with one identity instance; a Scene keeps its graph's world
    transforms and shares geometry between the nodes that show it. Bad content (NaN vertices, faces
    out of range, no geometry) is a :class:`~benzin.errors.ConfigError` naming the geometry.
    """
    tm = _trimesh()
    if isinstance(obj, tm.Scene):
        scene = obj
    elif isinstance(obj, (tm.Trimesh, tm.PointCloud, tm.path.Path3D)):
        scene = tm.Scene()
        scene.add_geometry(obj, geom_name=name or obj.metadata.get("name") or type(obj).__name__.lower())
    else:
        raise ConfigError("model_from_trimesh: expected a trimesh.Trimesh, PointCloud, Path3D or Scene, "
                          f"got {type(obj).__name__}")
    model = Model(path=f"<{name or 'trimesh.' + type(obj).__name__}>")
    try:
        return convert_scene(scene, model)
    except ConfigError as exc:
        raise ConfigError(f"model_from_trimesh: {exc}") from None
