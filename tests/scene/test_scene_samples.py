"""The Khronos sample models from ../shared/assets/gltf (skipped when that folder is absent)."""

import json
import warnings

import numpy as np
import pytest

from benzin.scene import load_model


def load(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(path, **kw)


def test_damaged_helmet(sample):
    m = load(sample("DamagedHelmet"))
    assert m.unique_triangle_count == 15452 and m.triangle_count == 15452
    assert len(m.meshes) == 1 and len(m.materials) == 1 and len(m.images) == 5 and m.texture_count == 5
    mat = m.materials[0]
    assert mat.emissive_factor == (1.0, 1.0, 1.0)
    assert [n for n, _ in mat.textures()] == ["base_color", "metallic_roughness", "normal", "occlusion", "emissive"]
    assert m.srgb_images() == {mat.base_color_texture.image, mat.emissive_texture.image}
    assert all(img.pixels.shape == (2048, 2048, 4) and img.pixels.dtype == np.uint8 for img in m.images)
    lo, hi = m.bounds()
    # POSITION min/max from the file, rotated by the node's +90° about X
    assert np.allclose(lo, (-0.9475, -0.9010, -1.1872), atol=1e-3) and np.allclose(hi,
                                                                                   (0.9425, 0.9010, 0.8128), atol=1e-3)
    p = m.meshes[0].primitives[0]
    assert p.tangents is not None and m.tangents_generated == 1  # the file has no TANGENT


def test_box_and_interleaved_equal(sample):
    a, b = load(sample("Box")), load(sample("BoxInterleaved"))
    pa, pb = a.meshes[0].primitives[0], b.meshes[0].primitives[0]
    assert a.triangle_count == b.triangle_count == 12
    for name in ("positions", "normals", "indices"):
        assert np.array_equal(getattr(pa, name), getattr(pb, name)), name
    assert np.allclose(a.bounds()[0], (-0.5, -0.5, -0.5)) and np.allclose(a.bounds()[1], (0.5, 0.5, 0.5))


def test_simple_sparse_accessor(sample):
    from benzin.scene.gltf.accessors import read_accessor
    from benzin.scene.gltf.container import read_document

    raw, _ = read_accessor(read_document(sample("SimpleSparseAccessor")), 1, "test")
    # the sparse accessor lifts vertices 8, 10, 12 of a flat 2x7 grid to y = 2, 3, 4
    assert raw[[8, 10, 12]].tolist() == [[1, 2, 0], [3, 3, 0], [5, 4, 0]]
    assert raw[7].tolist() == [0, 1, 0] and raw[:7, 1].tolist() == [0] * 7
    p = load(sample("SimpleSparseAccessor")).meshes[0].primitives[0]
    ys = sorted(set(np.round(p.positions[:, 1], 3)))
    assert ys == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert p.positions.max(axis=0).tolist() == [6.0, 4.0, 0.0]


def test_triangle_without_indices(sample):
    m = load(sample("TriangleWithoutIndices"))
    p = m.meshes[0].primitives[0]
    assert p.indices.tolist() == [0, 1, 2] and m.triangle_count == 1
    assert p.normals is not None and np.allclose(p.normals, (0, 0, 1))  # flat normals generated


def test_mesh_primitive_modes(sample):
    """Every glTF mode is kept with its mode; strips and loops become lists (the file indexes 7 vertices)."""
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        m = load_model(sample("MeshPrimitiveModes"))
    assert not rec and m.warnings == []
    prims = {me.name: me.primitives[0] for me in m.meshes}
    assert {name: p.mode for name, p in prims.items()} == {
        "mesh with POINTS": "points", "mesh with LINES": "lines", "mesh with LINE_LOOP": "lines",
        "mesh with LINE_STRIP": "lines", "mesh with TRIANGLES": "triangles",
        "mesh with GL_TRIANGLE_STRIP": "triangles", "mesh with GL_TRIANGLE_FAN": "triangles"}
    assert prims["mesh with POINTS"].indices.tolist() == list(range(7))
    assert prims["mesh with LINES"].indices.tolist() == [0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6]
    strip = [0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6]
    assert prims["mesh with LINE_STRIP"].indices.tolist() == strip
    assert prims["mesh with LINE_LOOP"].indices.tolist() == strip + [6, 0]
    for name in ("mesh with POINTS", "mesh with LINES", "mesh with LINE_LOOP", "mesh with LINE_STRIP"):
        assert prims[name].normals is None and prims[name].triangle_count == 0  # drawn unlit
    counts = {name: p.triangle_count for name, p in prims.items()}
    assert counts["mesh with TRIANGLES"] > 0 and counts["mesh with GL_TRIANGLE_STRIP"] > 0
    assert counts["mesh with GL_TRIANGLE_FAN"] > 0
    assert m.element_counts() == {"triangles": sum(counts.values()), "lines": 6 + 7 + 6, "points": 7}
    for p in prims.values():
        assert p.indices.size % {"points": 1, "lines": 2, "triangles": 3}[p.mode] == 0


def test_emissive_strength(sample):
    m = load(sample("EmissiveStrengthTest"))
    got = {mat.name: mat.emissive_strength for mat in m.materials}
    assert got == {"Emit1": 1.0, "Emit2": 2.0, "Emit4": 4.0, "Emit8": 8.0, "Emit16": 16.0, "FlatBackdrop": 1.0}
    assert "KHR_materials_emissive_strength" in m.extensions_used


def test_texture_settings_samplers(sample):
    m = load(sample("TextureSettingsTest"))
    by_name = {mat.name: mat for mat in m.materials}

    def sampler(name):
        return m.samplers[by_name[name].base_color_texture.sampler]

    assert sampler("TextureClampMaterialS").wrap_s == "clamp-to-edge"
    assert sampler("TextureClampMaterialT").wrap_t == "clamp-to-edge"
    assert sampler("TextureMirrorMaterialS").wrap_s == "mirror-repeat"
    assert sampler("TextureMirrorMaterialT").wrap_t == "mirror-repeat"
    assert sampler("TextureRepeatMaterialS").wrap_s == "repeat"
    assert by_name["DoubleSidedMaterial"].double_sided and not by_name["SingleSidedMaterial"].double_sided


def test_vertex_colors(sample):
    m = load(sample("VertexColorTest"))
    colored = [p for me in m.meshes for p in me.primitives if p.colors is not None]
    assert colored
    for p in colored:
        assert p.colors.shape == (p.vertex_count, 4) and p.colors.dtype == np.float32
        assert np.all((p.colors >= 0) & (p.colors <= 1))


def test_normal_tangent_test(sample):
    m = load(sample("NormalTangentTest"))
    p = m.meshes[0].primitives[0]
    mat = m.material_for(p)
    assert mat.normal_texture is not None and p.tangents is not None
    t, n = p.tangents[:, :3].astype(np.float64), p.normals.astype(np.float64)
    assert np.allclose(np.linalg.norm(t, axis=1), 1, atol=1e-4)
    assert np.abs(np.einsum("ij,ij->i", t, n)).max() < 1e-3
    assert set(np.unique(p.tangents[:, 3])) <= {-1.0, 1.0}


def test_metal_rough_spheres(sample):
    m = load(sample("MetalRoughSpheresNoTextures"))
    vals = {(round(x.metallic_factor, 3), round(x.roughness_factor, 3)) for x in m.materials}
    assert (0.0, 0.0) in vals and (1.0, 1.0) in vals and len(vals) >= 49
    assert all(not mat.textures() for mat in m.materials)


def test_toy_car_texture_transform(sample):
    m = load(sample("ToyCar"))
    fabric = next(x for x in m.materials if x.name == "Fabric")
    assert np.allclose(fabric.base_color_texture.transform, np.diag([3.0, 3.0, 1.0]))
    assert "KHR_texture_transform" in m.extensions_used
    assert not m.warnings  # sheen, clearcoat and transmission are read now
    assert fabric.sheen.color == (1.0, 0.0, 0.0) and fabric.sheen.roughness == 0.5
    body = next(x for x in m.materials if x.name == "ToyCar")
    assert body.clearcoat.factor == 1.0 and body.clearcoat.texture.image == 7
    glass = next(x for x in m.materials if x.name == "Glass")
    assert glass.transmission.factor == 1.0 and glass.volume is None
    assert fabric.metallic_factor == 0.0 and fabric.double_sided


def test_cesium_milk_truck_instances(sample):
    path = sample("CesiumMilkTruck")
    doc = json.loads(path.read_text())
    m = load(path)
    mesh_nodes = [n for n in doc["nodes"] if "mesh" in n]
    assert len(m.instances) == len(mesh_nodes) == 3
    wheel_mesh = next(i for i, me in enumerate(doc["meshes"]) if "Wheel" in me.get("name", ""))
    wheels = [i for i in m.instances if i.mesh == wheel_mesh]
    assert len(wheels) == 2 and not np.allclose(wheels[0].world, wheels[1].world)
    assert m.triangle_count > m.unique_triangle_count  # the wheel mesh is drawn twice


@pytest.mark.parametrize("name",
                         ["AlphaBlendModeTest", "BoomBoxWithAxes", "BoxTextured", "Duck", "SimpleMeshes", "Triangle",
                          "TextureEncodingTest"])
def test_other_samples_load(sample, name):
    m = load(sample(name))
    assert m.triangle_count > 0
    for me in m.meshes:
        for p in me.primitives:
            assert p.positions.dtype == np.float32 and p.indices.dtype == np.uint32
            assert p.indices.max() < p.vertex_count


def test_alpha_modes(sample):
    modes = {mat.alpha_mode for mat in load(sample("AlphaBlendModeTest")).materials}
    assert modes == {"OPAQUE", "MASK", "BLEND"}
