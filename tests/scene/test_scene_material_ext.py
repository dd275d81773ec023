"""The PBR extensions, KHR_materials_variants and the compressed-asset extensions as the importer reads them."""

import io
import logging
import math
import warnings

import numpy as np
import pytest

from benzin.errors import AssetError, ConfigError
from benzin.scene import load_model
from benzin.scene.gltf.image_sources import KTX2_MAGIC
from benzin.scene.model import FEATURE_CLEARCOAT, FEATURE_IOR, FEATURE_SHEEN, FEATURE_TRANSMISSION, FEATURE_VOLUME

TRI = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def _png(rgba) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.asarray(rgba, np.uint8)).save(buf, format="PNG")
    return buf.getvalue()


def _one_material(builder, tmp_path, material, used, name="m.gltf", **mesh):
    builder.json["extensionsUsed"] = used
    m = builder.add("materials", material)
    builder.triangle_mesh(TRI, indices=[0, 1, 2], material=m, **mesh)
    builder.node(mesh=0)
    return builder.write(tmp_path / name)


def test_every_pbr_extension_is_read(builder, tmp_path):
    tex = builder.add("textures", {"source": builder.add("images", {"uri": "data:image/png;base64,"
                                                                     + __import__("base64").b64encode(
                                                                         _png(np.full((2, 2, 4), 255))).decode()})})
    ext = {
        "KHR_materials_clearcoat": {"clearcoatFactor": 0.7, "clearcoatRoughnessFactor": 0.2,
                                    "clearcoatNormalTexture": {"index": tex, "scale": 0.5}},
        "KHR_materials_sheen": {"sheenColorFactor": [0.1, 0.2, 0.3], "sheenRoughnessFactor": 0.4,
                                "sheenColorTexture": {"index": tex}},
        "KHR_materials_specular": {"specularFactor": 0.3, "specularColorFactor": [2.0, 1.0, 0.5]},
        "KHR_materials_ior": {"ior": 1.8},
        "KHR_materials_transmission": {"transmissionFactor": 0.9},
        "KHR_materials_volume": {"thicknessFactor": 0.25, "attenuationDistance": 2.0,
                                 "attenuationColor": [0.5, 0.6, 0.7]},
        "KHR_materials_dispersion": {"dispersion": 0.4},
        "KHR_materials_iridescence": {"iridescenceFactor": 1.0, "iridescenceThicknessMaximum": 700},
    }
    m = load_model(_one_material(builder, tmp_path, {"extensions": ext}, sorted(ext))).materials[0]
    assert (m.clearcoat.factor, m.clearcoat.roughness, m.clearcoat.normal_texture.scale) == (0.7, 0.2, 0.5)
    assert m.sheen.color == (0.1, 0.2, 0.3) and m.sheen.color_texture.image == 0 and m.sheen.roughness == 0.4
    assert m.specular.color == (2.0, 1.0, 0.5) and m.specular.factor == 0.3  # colour factors above 1 are valid
    assert m.ior == 1.8 and m.transmission.factor == 0.9 and m.dispersion == 0.4
    assert (m.volume.thickness, m.volume.attenuation_distance, m.volume.attenuation_color) == (0.25, 2.0,
                                                                                              (0.5, 0.6, 0.7))
    assert (m.iridescence.ior, m.iridescence.thickness_min, m.iridescence.thickness_max) == (1.3, 100.0, 700.0)
    assert {FEATURE_CLEARCOAT, FEATURE_SHEEN, FEATURE_IOR, FEATURE_TRANSMISSION, FEATURE_VOLUME} <= m.features()


def test_defaults_are_the_specifications(builder, tmp_path):
    ext = {"KHR_materials_clearcoat": {}, "KHR_materials_sheen": {}, "KHR_materials_volume": {}}
    m = load_model(_one_material(builder, tmp_path, {"extensions": ext}, sorted(ext))).materials[0]
    assert m.clearcoat.factor == 0.0 and m.sheen.color == (0.0, 0.0, 0.0) and m.ior == 1.5
    assert m.volume is None  # volume without (diffuse) transmission has no effect (the spec)
    assert FEATURE_IOR not in m.features()


def test_anisotropy_and_diffuse_transmission_are_read(builder, tmp_path):
    from benzin.scene.model import FEATURE_ANISOTROPY, FEATURE_DIFFUSE_TRANSMISSION, FEATURE_TANGENTS

    ext = {"KHR_materials_anisotropy": {"anisotropyStrength": 0.6, "anisotropyRotation": 1.2},
           "KHR_materials_diffuse_transmission": {"diffuseTransmissionFactor": 0.4,
                                                  "diffuseTransmissionColorFactor": [0.2, 0.9, 0.3]}}
    model = load_model(_one_material(builder, tmp_path, {"extensions": ext}, sorted(ext), NORMAL=[[0, 0, 1]] * 3,
                                     TEXCOORD_0=[[0, 0], [1, 0], [0, 1]]))
    m, prim = model.materials[0], model.meshes[0].primitives[0]
    assert (m.anisotropy.strength, m.anisotropy.rotation, m.anisotropy.texture) == (0.6, 1.2, None)
    assert (m.diffuse_transmission.factor, m.diffuse_transmission.color) == (0.4, (0.2, 0.9, 0.3))
    # the anisotropy direction lives in the tangent frame: generated (MikkTSpace-style) when the file has none
    assert prim.tangents is not None and np.allclose(prim.tangents[:, :3], [1, 0, 0], atol=1e-6)
    assert {FEATURE_ANISOTROPY, FEATURE_DIFFUSE_TRANSMISSION, FEATURE_TANGENTS} <= m.features(prim)
    d = load_model(_one_material(builder, tmp_path, {"extensions": {"KHR_materials_anisotropy": {}}},
                                 ["KHR_materials_anisotropy"], name="d.gltf")).materials[-1]
    assert d.anisotropy.strength == 0.0 and d.anisotropy.rotation == 0.0  # the specification's defaults
    # a volume under diffuse transmission (no transmission) is kept: its attenuation of the transmitted lobe
    ext["KHR_materials_volume"] = {"thicknessFactor": 0.5, "attenuationDistance": 0.3, "attenuationColor": [1, 0.5, 0]}
    v = load_model(_one_material(builder, tmp_path, {"extensions": ext}, sorted(ext), name="v.gltf")).materials[-1]
    assert (v.volume.thickness, v.volume.attenuation_distance, v.volume.attenuation_color) == (0.5, 0.3, (1, 0.5, 0))
    assert FEATURE_VOLUME not in v.features()  # no refraction pass: the lobe's permutation does it


@pytest.mark.parametrize("ext, value, pointer", [
    ({"KHR_materials_anisotropy": {"anisotropyStrength": 1.5}}, None, "KHR_materials_anisotropy/anisotropyStrength"),
    ({"KHR_materials_diffuse_transmission": {"diffuseTransmissionColorFactor": [0, 2, 0]}}, None,
     "KHR_materials_diffuse_transmission/diffuseTransmissionColorFactor"),
    ({"KHR_materials_clearcoat": {"clearcoatFactor": 1.5}}, None, "KHR_materials_clearcoat/clearcoatFactor"),
    ({"KHR_materials_ior": {"ior": 0.5}}, None, "KHR_materials_ior/ior"),
    ({"KHR_materials_sheen": {"sheenColorFactor": [2, 0, 0]}}, None, "KHR_materials_sheen/sheenColorFactor"),
    ({"KHR_materials_transmission": {"transmissionFactor": 1},
      "KHR_materials_volume": {"attenuationDistance": 0}}, None, "KHR_materials_volume/attenuationDistance"),
])
def test_bad_values_name_their_pointer(builder, tmp_path, ext, value, pointer):
    with pytest.raises(AssetError) as e:
        load_model(_one_material(builder, tmp_path, {"extensions": ext}, sorted(ext)))
    assert f"/materials/0/extensions/{pointer}" in str(e.value)


def test_variants_select_materials_by_name(builder, tmp_path):
    builder.json["extensionsUsed"] = ["KHR_materials_variants"]
    builder.json["extensions"] = {"KHR_materials_variants": {"variants": [{"name": "red"}, {"name": "blue"}]}}
    mats = [builder.add("materials", {"name": n}) for n in ("grey", "red", "blue")]
    builder.triangle_mesh(TRI, indices=[0, 1, 2], material=mats[0])
    builder.json["meshes"][0]["primitives"][0]["extensions"] = {"KHR_materials_variants": {"mappings": [
        {"material": 1, "variants": [0]}, {"material": 2, "variants": [1]}]}}
    builder.node(mesh=0)
    m = load_model(builder.write(tmp_path / "v.gltf"))
    assert m.variants == ["red", "blue"]
    mat_of = lambda model: model.materials[model.meshes[0].primitives[0].material].name  # noqa: E731
    assert [mat_of(m.with_variant(v)) for v in ("red", "blue", None)] == ["red", "blue", "grey"]
    assert mat_of(m.with_variant("red").with_variant("blue")) == "blue"  # always from the file's defaults
    assert m.with_variant("red").meshes[0].primitives[0].positions is m.meshes[0].primitives[0].positions
    with pytest.raises(ConfigError, match="'green'.*'red', 'blue'"):
        m.with_variant("green")
    builder.json["meshes"][0]["primitives"][0]["extensions"]["KHR_materials_variants"]["mappings"][0]["variants"] = [5]
    with pytest.raises(AssetError, match="mappings/0/variants/0"):
        load_model(builder.write(tmp_path / "bad.gltf"))


def test_world_variants_switch_every_model(builder, tmp_path):
    from benzin.scene import ModelInstance, World
    from benzin.scene.world_variants import apply_variant, variant_names

    builder.json["extensionsUsed"] = ["KHR_materials_variants"]
    builder.json["extensions"] = {"KHR_materials_variants": {"variants": [{"name": "red"}]}}
    mats = [builder.add("materials", {"name": n}) for n in ("grey", "red")]
    builder.triangle_mesh(TRI, indices=[0, 1, 2], material=mats[0])
    builder.json["meshes"][0]["primitives"][0]["extensions"] = {"KHR_materials_variants": {"mappings": [
        {"material": 1, "variants": [0]}]}}
    builder.node(mesh=0)
    m = load_model(builder.write(tmp_path / "v.gltf"))
    world = World()
    ents = [world.create_entity(ModelInstance(m)) for _ in range(2)]
    assert variant_names(world) == ["red"]
    mat_of = lambda e: (lambda mod: mod.materials[mod.meshes[0].primitives[0].material].name)(  # noqa: E731
        world.component_for_entity(e, ModelInstance).model)
    assert apply_variant(world, "red") == 2 and [mat_of(e) for e in ents] == ["red", "red"]
    assert apply_variant(world, None) == 2 and [mat_of(e) for e in ents] == ["grey", "grey"]
    with pytest.raises(ConfigError, match="'blue'.*red"):
        apply_variant(world, "blue")


def test_webp_source_is_preferred(builder, tmp_path):
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.full((4, 4, 3), (10, 200, 30), np.uint8)).save(buf, format="WEBP", lossless=True)
    webp = builder.add("images", {"bufferView": builder.view(buf.getvalue()), "mimeType": "image/webp"})
    png = builder.add("images", {"bufferView": builder.view(_png(np.zeros((4, 4, 4)))), "mimeType": "image/png"})
    tex = builder.add("textures", {"source": png, "extensions": {"EXT_texture_webp": {"source": webp}}})
    p = _one_material(builder, tmp_path, {"pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}},
                      ["EXT_texture_webp"])
    m = load_model(p)
    ref = m.materials[0].base_color_texture
    assert ref.image == webp and tuple(m.images[ref.image].pixels[0, 0]) == (10, 200, 30, 255)


def test_basisu_required_is_refused_optional_falls_back(builder, tmp_path, caplog):
    ktx = builder.add("images", {"bufferView": builder.view(KTX2_MAGIC + bytes(64)), "mimeType": "image/ktx2"})
    png = builder.add("images", {"bufferView": builder.view(_png(np.full((2, 2, 4), 99))), "mimeType": "image/png"})
    tex = builder.add("textures", {"source": png, "extensions": {"KHR_texture_basisu": {"source": ktx}}})
    builder.json["extensionsRequired"] = ["KHR_texture_basisu"]
    p = _one_material(builder, tmp_path, {"pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}},
                      ["KHR_texture_basisu"], name="req.gltf")
    with pytest.raises(AssetError, match="KHR_texture_basisu.*transcoder"):
        load_model(p)
    builder.json.pop("extensionsRequired")
    with caplog.at_level(logging.WARNING, logger="benzin.scene"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = load_model(builder.write(tmp_path / "opt.gltf"))
    assert len(m.warnings) == 1 and "KHR_texture_basisu" in m.warnings[0]  # one line
    assert m.materials[0].base_color_texture.image == png


def _grid(n=6):
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    pos = np.c_[x.ravel(), y.ravel(), np.sin(3 * x.ravel()) * 0.1].astype(np.float32)
    q = np.arange(n * n).reshape(n, n)
    a, b, c, d = q[:-1, :-1].ravel(), q[:-1, 1:].ravel(), q[1:, :-1].ravel(), q[1:, 1:].ravel()
    return pos, np.c_[a, b, d, a, d, c].reshape(-1, 3).astype(np.uint32)


def test_draco_mesh_decodes(builder, tmp_path):
    import DracoPy

    pos, faces = _grid()
    uv = pos[:, :2].astype(np.float64)
    blob = DracoPy.encode(pos, faces, preserve_order=True, quantization_bits=16, tex_coord=uv)
    ids = {a["num_components"]: a["unique_id"] for a in DracoPy.decode(blob).attributes}  # the file names them
    bv = builder.view(blob)
    builder.json["extensionsUsed"] = builder.json["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    acc = lambda t, n, ct=5126: builder.add("accessors", {"componentType": ct, "count": n, "type": t})  # noqa: E731
    p_acc = acc("VEC3", len(pos))
    builder.json["accessors"][p_acc].update(min=pos.min(0).tolist(), max=pos.max(0).tolist())
    prim = {"attributes": {"POSITION": p_acc, "TEXCOORD_0": acc("VEC2", len(pos))},
            "indices": acc("SCALAR", faces.size, 5125),
            "extensions": {"KHR_draco_mesh_compression": {"bufferView": bv,
                                                          "attributes": {"POSITION": ids[3], "TEXCOORD_0": ids[2]}}}}
    builder.add("meshes", {"primitives": [prim]})
    builder.node(mesh=0)
    m = load_model(builder.write(tmp_path / "draco.gltf"))
    p = m.meshes[0].primitives[0]
    # 16-bit quantisation over a unit box: within 1 / 2^16 of the originals (no NORMAL: un-welded, flat)
    corners = faces.ravel()
    assert np.abs(p.positions - pos[corners]).max() < 2e-5 and len(p.indices) == faces.size
    assert np.abs(p.texcoord0 - uv[corners]).max() < 1e-3


def test_meshopt_buffers_decode(builder, tmp_path):
    import meshoptimizer as mo

    pos, faces = _grid()
    verts = np.c_[pos, np.ones(len(pos), np.float32)].astype(np.float32)  # stride 16
    vbuf = bytes(mo.encode_vertex_buffer(verts, len(verts), 16))
    ibuf = bytes(mo.encode_index_buffer(faces.ravel(), faces.size, 4))
    builder.bin += b"\0" * (-len(builder.bin) % 4)
    ext = "EXT_meshopt_compression"
    builder.json["extensionsUsed"] = builder.json["extensionsRequired"] = [ext]

    def compressed_view(data, stride, count, mode):
        builder.bin += b"\0" * (-len(builder.bin) % 4)
        off = len(builder.bin)
        builder.bin += data
        return builder.add("bufferViews", {"buffer": 0, "byteLength": count * stride, "byteStride": stride
                                           if mode == "ATTRIBUTES" else None,
                                           "extensions": {ext: {"buffer": 0, "byteOffset": off, "byteLength": len(data),
                                                                "byteStride": stride, "count": count, "mode": mode}}})

    vv = compressed_view(vbuf, 16, len(verts), "ATTRIBUTES")
    iv = compressed_view(ibuf, 4, faces.size, "TRIANGLES")
    for bv in (vv, iv):
        builder.json["bufferViews"][bv] = {k: v for k, v in builder.json["bufferViews"][bv].items() if v is not None}
    pa = builder.add("accessors", {"bufferView": vv, "componentType": 5126, "count": len(verts), "type": "VEC3",
                                   "min": pos.min(0).tolist(), "max": pos.max(0).tolist()})
    ia = builder.add("accessors", {"bufferView": iv, "componentType": 5125, "count": faces.size, "type": "SCALAR"})
    builder.add("meshes", {"primitives": [{"attributes": {"POSITION": pa}, "indices": ia}]})
    builder.node(mesh=0)
    builder.byte_length = None
    m = load_model(builder.write(tmp_path / "meshopt.gltf"))
    p = m.meshes[0].primitives[0]
    # lossless; the index codec may rotate a triangle's corners, and without NORMAL the importer un-welds them
    def tris(a):
        t = np.round(np.asarray(a, np.float64).reshape(-1, 3, 3), 6)
        t = np.array([sorted(map(tuple, x)) for x in t])
        return t[np.lexsort(t.reshape(len(t), -1).T[::-1])]
    assert np.array_equal(tris(p.positions[p.indices]), tris(pos[faces.ravel()])) and len(p.indices) == faces.size
    assert math.isfinite(float(p.positions.sum()))
