"""trimesh objects -> Model: geometry, normals, visuals, PBR materials, point clouds, paths, scene graphs;
and OBJ/STL/PLY loads stay quiet on stderr (no scipy traceback) with their notes in Model.warnings."""

import logging
import subprocess
import sys

import numpy as np
import pytest
import trimesh
from PIL import Image as PILImage
from trimesh.path.entities import Line
from trimesh.visual.material import PBRMaterial, SimpleMaterial

from benzin.errors import AssetError, ConfigError
from benzin.scene import Model, as_model, load_model, model_from_trimesh
from benzin.scene.array_checks import srgb_to_linear


def only(model):
    assert len(model.meshes) == 1
    return model.meshes[0].primitives[0]


def test_trimesh_box_geometry_and_area_weighted_normals():
    box = trimesh.creation.box(extents=(2, 4, 6))
    m = model_from_trimesh(box)
    p = only(m)
    assert p.mode == "triangles" and m.triangle_count == 12 and p.vertex_count == len(box.vertices)
    assert np.array_equal(p.indices.reshape(-1, 3), box.faces)
    # float64 reference: each triangle adds its unnormalised cross product (2 x area x normal) to its corners
    ref = np.zeros((len(box.vertices), 3))
    for f in box.faces:
        ref[f] += np.cross(box.vertices[f[1]] - box.vertices[f[0]], box.vertices[f[2]] - box.vertices[f[0]])
    ref /= np.linalg.norm(ref, axis=1, keepdims=True)
    assert np.abs(p.normals - ref).max() < 1e-6
    # not the plain face average: on this box the big (4x6) faces pull the corner normals towards +-X
    assert np.all(np.abs(p.normals[:, 0]) > np.abs(p.normals[:, 2]))
    assert m.material_for(p).metallic_factor == 0.0  # no visuals: the plain dielectric


def test_vertex_and_face_colours():
    box = trimesh.creation.box()
    box.visual.vertex_colors = np.tile([255, 128, 0, 255], (8, 1)).astype(np.uint8)
    p = only(model_from_trimesh(box))
    assert np.allclose(p.colors[0], [1.0, srgb_to_linear(128 / 255), 0.0, 1.0], atol=1e-6)
    box = trimesh.creation.box()
    fc = np.zeros((12, 4), np.uint8)
    fc[:, 3] = 255
    fc[::2, 0] = 255  # even triangles red, odd ones black
    box.visual.face_colors = fc
    p = only(model_from_trimesh(box))
    assert p.vertex_count == 36 and p.indices.tolist() == list(range(36))  # un-welded per triangle
    assert np.allclose(p.colors.reshape(12, 3, 4)[:, :, 0], np.repeat([[1.0], [0.0]] * 6, 3, axis=1))
    assert np.allclose(p.positions, box.vertices[box.faces].reshape(-1, 3))


def test_texture_visuals_with_pbr_material():
    quad = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], faces=[[0, 1, 2], [0, 2, 3]],
                           process=False)
    img = PILImage.fromarray(np.full((4, 8, 3), (10, 20, 30), np.uint8))
    nrm = PILImage.fromarray(np.full((2, 2, 3), (128, 128, 255), np.uint8))
    mat = PBRMaterial(baseColorFactor=[0.5, 0.25, 1.0, 1.0], metallicFactor=0.2, roughnessFactor=0.7,
                      baseColorTexture=img, normalTexture=nrm, emissiveFactor=[0.1, 0, 0], alphaMode="MASK",
                      alphaCutoff=0.3, doubleSided=True)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float64)  # trimesh: origin bottom-left
    quad.visual = trimesh.visual.TextureVisuals(uv=uv, material=mat)
    m = model_from_trimesh(quad)
    p = only(m)
    assert np.allclose(p.texcoord0, np.c_[uv[:, 0], 1 - uv[:, 1]])  # glTF: origin top-left
    got = m.material_for(p)
    assert np.allclose(got.base_color_factor, (0.5, 0.25, 1.0, 1.0), atol=1 / 255)  # linear, as in glTF
    assert (got.metallic_factor, got.roughness_factor) == pytest.approx((0.2, 0.7))
    assert got.emissive_factor == pytest.approx((0.1, 0, 0)) and got.alpha_mode == "MASK" and got.alpha_cutoff == 0.3
    assert got.double_sided and got.base_color_texture.image != got.normal_texture.image
    assert m.images[got.base_color_texture.image].pixels.shape == (4, 8, 4)
    assert tuple(m.images[got.base_color_texture.image].pixels[0, 0]) == (10, 20, 30, 255)
    # the normal map gets generated tangents: u along +X, glTF v down = -Y here -> (1, 0, 0, +1)
    assert np.allclose(p.tangents, (1, 0, 0, 1), atol=1e-6) and m.tangents_generated == 1


def test_simple_material_colour_is_srgb():
    quad = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]], process=False)
    quad.visual = trimesh.visual.TextureVisuals(uv=np.zeros((3, 2)),
                                                material=SimpleMaterial(diffuse=[128, 255, 0, 255]))
    m = model_from_trimesh(quad)
    got = m.material_for(only(m))
    assert got.base_color_factor == pytest.approx((float(srgb_to_linear(128 / 255)), 1.0, 0.0, 1.0))
    assert (got.metallic_factor, got.roughness_factor) == (0.0, 1.0)


def test_scene_graph_transforms_and_shared_geometry():
    box = trimesh.creation.box()
    scene = trimesh.Scene()
    a = np.eye(4)
    a[:3, 3] = (5, 0, 0)
    b = trimesh.transformations.rotation_matrix(np.pi / 2, (0, 0, 1))
    b[:3, 3] = (0, -3, 0)
    scene.add_geometry(box, geom_name="box", node_name="left", transform=a)
    scene.graph.update(frame_to="right", matrix=b, geometry="box")  # a second node showing the same geometry
    cloud = trimesh.PointCloud(np.random.default_rng(0).normal(size=(10, 3)), colors=np.full((10, 4), 255, np.uint8))
    scene.add_geometry(cloud, geom_name="cloud", node_name="cloud")
    m = model_from_trimesh(scene)
    names = [me.name for me in m.meshes]
    assert sorted(names) == ["box", "cloud"] and len(m.instances) == 3
    worlds = {m.nodes[i.node].name: (m.meshes[i.mesh].name, i.world) for i in m.instances}
    assert worlds["left"][0] == worlds["right"][0] == "box"
    assert np.allclose(worlds["left"][1], a) and np.allclose(worlds["right"][1], b)
    assert m.element_counts() == {"triangles": 24, "lines": 0, "points": 10}
    lo, hi = m.bounds()
    assert np.allclose(lo[:2], np.minimum(np.r_[4.5, -3.5], cloud.vertices.min(0)[:2]))
    pc = [me for me in m.meshes if me.name == "cloud"][0].primitives[0]
    assert pc.mode == "points" and np.all(pc.colors == 1) and m.material_for(pc).unlit


def test_path3d_becomes_lines_with_entity_colours():
    verts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 1]], float)
    path = trimesh.path.Path3D(entities=[Line([0, 1, 2, 0]), Line([2, 3])], vertices=verts,  # a closed triangle + 1
                               colors=np.array([[255, 0, 0, 255], [0, 0, 255, 255]], np.uint8))
    p = only(model_from_trimesh(path))
    assert p.mode == "lines" and p.element_count == 4
    segs = p.positions[p.indices.reshape(-1, 2)]
    assert np.allclose(segs[:3], verts[[[0, 1], [1, 2], [2, 0]]]) and np.allclose(segs[3], verts[[2, 3]])
    assert np.allclose(p.colors[p.indices[:6]], (1, 0, 0, 1)) and np.allclose(p.colors[p.indices[6:]], (0, 0, 1, 1))


def test_bad_trimesh_content_is_a_config_error():
    with pytest.raises(ConfigError, match="model_from_trimesh: expected a trimesh"):
        model_from_trimesh(np.zeros((3, 3)))
    bad = trimesh.Trimesh(vertices=[[0, 0, 0], [1, 0, np.nan], [0, 1, 0]], faces=[[0, 1, 2]], process=False)
    msg = r"model_from_trimesh: geometry 'mesh': vertices: NaN or Inf \(first at row 1\)"
    with pytest.raises(ConfigError, match=msg):
        model_from_trimesh(bad, name="mesh")
    with pytest.raises(ConfigError, match="contains no mesh"):
        model_from_trimesh(trimesh.Scene())


def test_as_model_accepts_what_callers_hand_in(tmp_path):
    box = trimesh.creation.box()
    path = tmp_path / "box.stl"
    box.export(path)
    for obj in (str(path), path, box, trimesh.Scene(box)):
        assert isinstance(as_model(obj), Model) and as_model(obj).triangle_count == 12
    m = load_model(path)
    assert as_model(m) is m
    msg = r"^scene: expected a file path, a benzin Model or a trimesh object, got ndarray \(for arrays use mesh_from"
    with pytest.raises(ConfigError, match=msg):
        as_model(np.zeros((3, 3)), argument="scene")
    with pytest.raises(ConfigError, match="got NoneType"):
        as_model(None)
    with pytest.raises(AssetError, match="file not found"):
        as_model(tmp_path / "missing.obj")


@pytest.mark.parametrize("ext", ["obj", "stl", "ply", "off"])
def test_mesh_file_loads_print_nothing(tmp_path, ext):
    """trimesh computes vertex normals through scipy.sparse and logs a traceback without scipy; benzin's
    own normals avoid that path, and trimesh's log records never reach stderr."""
    path = tmp_path / f"box.{ext}"
    trimesh.creation.box().export(path)
    code = f"from benzin.scene import load_model; m = load_model({str(path)!r}); print(m.triangle_count, m.warnings)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "12 []" and r.stderr == "", r.stderr


def test_trimesh_log_records_become_one_line_warnings(tmp_path, caplog, monkeypatch):
    path = tmp_path / "tri.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    real_load = trimesh.load

    def noisy_load(*a, **kw):
        try:
            raise ModuleNotFoundError("No module named 'scipy'")
        except ModuleNotFoundError:
            logging.getLogger("trimesh").warning("unable to use sparse matrix,\nfalling back!", exc_info=True)
        return real_load(*a, **kw)

    monkeypatch.setattr(trimesh, "load", noisy_load)
    with caplog.at_level(logging.WARNING):
        m = load_model(path)
    assert m.warnings == [f"{path}: trimesh: unable to use sparse matrix, falling back!"]
    records = [r for r in caplog.records if r.name.startswith(("benzin", "trimesh"))]
    assert [(r.name, r.getMessage(), r.exc_info) for r in records] == [("benzin.scene", m.warnings[0], None)]
