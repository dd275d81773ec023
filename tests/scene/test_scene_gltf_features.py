"""Small glTF files written by the tests, one feature each."""

import base64
import io
import logging
import math
import warnings

import imageio.v3 as iio
import numpy as np
import pytest

from benzin.errors import AssetError
from benzin.scene import load_model
from benzin.scene.gltf.accessors import read_float
from benzin.scene.gltf.container import read_document
from benzin.scene.gltf.materials import texture_transform_matrix
from benzin.scene.mathutil import quat_to_matrix

ALL_CT = (5120, 5121, 5122, 5123, 5125, 5126)
TRI = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def quiet_load(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(path, **kw)


def test_every_component_type_and_normalized(builder, tmp_path):
    data = {
        np.int8: np.array([-128, -127, 0, 127], np.int8),
        np.uint8: np.array([0, 51, 255, 1], np.uint8),
        np.int16: np.array([-32768, -32767, 0, 32767], np.int16),
        np.uint16: np.array([0, 65535, 13107, 1], np.uint16),
        np.uint32: np.array([0, 1, 70000, 2**32 - 1], np.uint32),
        np.float32: np.array([0.5, -1.5, 3.25, 1e-3], np.float32),
    }
    plain, norm = {}, {}
    for t, a in data.items():
        plain[t] = builder.accessor(a)
        if t not in (np.uint32, np.float32):
            norm[t] = builder.accessor(a, normalized=True)
    builder.node()
    doc = read_document(builder.write(tmp_path / "ct.gltf"))
    for t, i in plain.items():
        got = read_float(doc, i, "t", ("SCALAR",), ALL_CT)[:, 0]
        assert np.array_equal(got, data[t].astype(np.float32)), t
    expect = {
        np.int8: [-1.0, -1.0, 0.0, 1.0],  # max(c/127, -1)
        np.uint8: [0.0, 0.2, 1.0, 1 / 255],
        np.int16: [-1.0, -1.0, 0.0, 1.0],
        np.uint16: [0.0, 1.0, 0.2, 1 / 65535],
    }
    for t, i in norm.items():
        assert np.allclose(read_float(doc, i, "t", ("SCALAR",), ALL_CT)[:, 0], expect[t]), t


def test_byte_stride_interleaved(builder, tmp_path):
    pos = np.array(TRI, np.float32)
    nrm = np.tile(np.float32([0, 0, 1]), (3, 1))
    inter = np.hstack([pos, nrm]).astype(np.float32)  # 24-byte stride
    bv = builder.view(inter.tobytes(), stride=24)
    a_pos = builder.add("accessors",
                        {"bufferView": bv, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0],
                         "max": [1, 1, 0]})
    a_nrm = builder.add("accessors",
                        {"bufferView": bv, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"})
    builder.add("meshes", {"primitives": [{"attributes": {"POSITION": a_pos, "NORMAL": a_nrm}}]})
    builder.node(mesh=0)
    p = quiet_load(builder.write(tmp_path / "stride.gltf")).meshes[0].primitives[0]
    assert np.array_equal(p.positions, pos) and np.array_equal(p.normals, nrm)


def test_sparse_and_missing_buffer_view(builder, tmp_path):
    idx = builder.view(np.array([1, 2], np.uint16).tobytes())
    val = builder.view(np.array([[1, 0, 0], [0, 1, 0]], np.float32).tobytes())
    a = builder.add("accessors", {"componentType": 5126, "count": 3, "type": "VEC3",
                                  "sparse": {"count": 2, "indices": {"bufferView": idx, "componentType": 5123},
                                             "values": {"bufferView": val}}})
    zeros = builder.add("accessors", {"componentType": 5126, "count": 3, "type": "VEC2"})
    builder.add("meshes", {"primitives": [{"attributes": {"POSITION": a, "TEXCOORD_0": zeros}}]})
    builder.node(mesh=0)
    p = quiet_load(builder.write(tmp_path / "sparse.gltf")).meshes[0].primitives[0]
    assert np.array_equal(p.positions, np.array(TRI, np.float32))
    assert np.array_equal(p.texcoord0, np.zeros((3, 2), np.float32))


@pytest.mark.parametrize("mode", ["gltf", "datauri", "glb"])
def test_buffer_sources(triangle_file, mode):
    _, path = triangle_file(mode=mode, name="t.glb" if mode == "glb" else "t.gltf")
    m = quiet_load(path)
    assert m.triangle_count == 1 and np.array_equal(m.meshes[0].primitives[0].positions, np.array(TRI, np.float32))


def test_strips_and_fans(builder, tmp_path):
    quad = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [1, 2, 0]]
    builder.triangle_mesh(quad, indices=[0, 1, 2, 3, 4], mode=5)
    builder.triangle_mesh(quad, indices=[0, 1, 3, 2], mode=6)
    builder.node(mesh=0)
    builder.node(mesh=1)
    m = quiet_load(builder.write(tmp_path / "modes.gltf"))
    strip, fan = (m.meshes[i].primitives[0] for i in (0, 1))
    # spec: strip triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}); fan triangle i = (v_{i+1}, v_{i+2}, v_0)
    # (without NORMAL the vertices are un-welded, so compare the positions triangle by triangle)
    q = np.array(quad, np.float32)
    assert np.array_equal(strip.positions[strip.indices].reshape(-1, 3, 3), q[[[0, 1, 2], [1, 3, 2], [2, 3, 4]]])
    assert np.array_equal(fan.positions[fan.indices].reshape(-1, 3, 3), q[[[1, 3, 0], [3, 2, 0]]])
    for p in (strip, fan):  # all CCW seen from +Z like the source strip/fan
        t = p.positions[p.indices].reshape(-1, 3, 3)
        assert np.all(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])[:, 2] > 0)


def test_trs_order_and_matrix_node(builder, tmp_path):
    builder.triangle_mesh()
    q = [0, math.sin(math.pi / 8), 0, math.cos(math.pi / 8)]  # 45° about Y
    builder.node(mesh=0, translation=[1, 2, 3], rotation=q, scale=[2, 1, 0.5])
    mat = np.eye(4)
    mat[:3, 3] = (5, 0, 0)
    mat[0, 1] = 0.5  # a shear only expressible as a matrix
    builder.node(mesh=0, matrix=mat.T.reshape(-1).tolist())  # column-major in the file
    m = quiet_load(builder.write(tmp_path / "trs.gltf"))
    T = np.eye(4)
    T[:3, 3] = (1, 2, 3)
    R = np.eye(4)
    R[:3, :3] = quat_to_matrix(q)
    S = np.diag([2, 1, 0.5, 1.0])
    assert np.allclose(m.instances[0].world, T @ R @ S)
    assert not np.allclose(m.instances[0].world, T @ S @ R)
    assert np.allclose(m.instances[1].world, mat)


def test_hierarchy_multiple_scenes_and_shared_mesh(builder, tmp_path):
    builder.triangle_mesh()
    child = builder.node(root=False, mesh=0, translation=[0, 1, 0])
    parent = builder.node(children=[child], translation=[10, 0, 0], mesh=0)
    other = builder.node(root=False, mesh=0, translation=[0, 0, -4])
    builder.json["scenes"].append({"name": "second", "nodes": [other]})
    path = builder.write(tmp_path / "scenes.gltf")
    m = quiet_load(path)
    assert m.scene == 0 and len(m.scenes) == 2 and len(m.meshes) == 1
    assert len(m.instances) == 2 and {i.mesh for i in m.instances} == {0}  # one mesh, two placements
    assert m.nodes[0].source == parent and m.nodes[1].parent == 0
    assert np.allclose(m.instances[1].world[:3, 3], (10, 1, 0))
    m2 = quiet_load(path, scene=1)
    assert m2.scene == 1 and len(m2.instances) == 1 and np.allclose(m2.instances[0].world[:3, 3], (0, 0, -4))
    with pytest.raises(AssetError, match="/scenes/5"):
        load_model(path, scene=5)


def test_ext_mesh_gpu_instancing(builder, tmp_path):
    builder.triangle_mesh()
    t = builder.accessor(np.array([[0, 0, 0], [2, 0, 0], [4, 0, 0]], np.float32))
    s = builder.accessor(np.array([[1, 1, 1], [2, 2, 2], [1, 1, 1]], np.float32))
    builder.node(mesh=0, translation=[0, 5, 0],
                 extensions={"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": t, "SCALE": s}}})
    builder.json["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
    m = quiet_load(builder.write(tmp_path / "inst.gltf"))
    assert len(m.instances) == 1 and m.instance_count == 3 and m.triangle_count == 3  # one array, not 3 objects
    mats = m.instances[0].matrices()
    assert np.allclose(mats[:, :3, 3], [[0, 5, 0], [2, 5, 0], [4, 5, 0]])
    assert np.allclose(mats[1, :3, :3], 2 * np.eye(3))
    lo, hi = m.bounds()
    # the unit triangle at x 0..1, scaled 2 at x 2..4 (y 5..7), at x 4..5; all lifted by the node's y = 5
    assert np.allclose(lo, [0, 5, 0]) and np.allclose(hi, [5, 7, 0])


def test_negative_determinant_is_mirrored(builder, tmp_path):
    builder.triangle_mesh(indices=[0, 1, 2])
    builder.node(mesh=0, scale=[-1, 1, 1])
    builder.node(mesh=0)
    m = quiet_load(builder.write(tmp_path / "mirror.gltf"))
    assert m.instances[0].mirrored and not m.instances[1].mirrored
    assert m.meshes[0].primitives[0].indices.tolist() == [0, 1, 2]  # winding left to the renderer


def _png_bytes():
    buf = io.BytesIO()
    iio.imwrite(buf, np.full((2, 3, 3), 200, np.uint8), extension=".png")
    return buf.getvalue()


def test_materials_images_and_texture_transform(builder, tmp_path):
    png = _png_bytes()
    (tmp_path / "tex.png").write_bytes(png)
    builder.add("images", {"uri": "tex.png"})
    builder.add("images", {"uri": "data:image/png;base64," + base64.b64encode(png).decode()})
    builder.add("images", {"bufferView": builder.view(png), "mimeType": "image/png"})
    builder.add("samplers", {"magFilter": 9728, "minFilter": 9986, "wrapS": 33071, "wrapT": 33648})
    for i in range(3):
        builder.add("textures", {"source": i, "sampler": 0})
    tt = {"offset": [0.25, 0.5], "rotation": 0.3, "scale": [2, 3], "texCoord": 1}
    builder.add("materials", {
        "pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.25, 1], "metallicFactor": 0.2, "roughnessFactor": 0.7,
                                 "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": tt}},
                                 "metallicRoughnessTexture": {"index": 1, "texCoord": 1}},
        "normalTexture": {"index": 2, "scale": 0.5}, "occlusionTexture": {"index": 1, "strength": 0.3},
        "emissiveTexture": {"index": 2}, "emissiveFactor": [1, 1, 0], "alphaMode": "MASK", "alphaCutoff": 0.3,
        "doubleSided": True,
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 5}, "KHR_materials_unlit": {}},
    })
    uv = [[0, 0], [1, 0], [0, 1]]
    builder.triangle_mesh(material=0, TEXCOORD_0=uv, TEXCOORD_1=uv, NORMAL=[[0, 0, 1]] * 3)
    builder.node(mesh=0)
    builder.json["extensionsUsed"] = ["KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_unlit"]
    m = load_model(builder.write(tmp_path / "mat.gltf"))
    mat = m.materials[0]
    assert [img.pixels.shape for img in m.images] == [(2, 3, 4)] * 3
    assert m.images[0].source.endswith("tex.png") and m.images[1].source == "data-uri"
    assert m.images[2].source.startswith("bufferView")
    assert all(np.all(img.pixels[..., 3] == 255) and np.all(img.pixels[..., 0] == 200) for img in m.images)
    assert m.samplers[0].mag_filter == "nearest" and m.samplers[0].min_filter == "nearest"
    assert m.samplers[0].mipmap_filter == "linear"
    assert m.samplers[0].wrap_s == "clamp-to-edge" and m.samplers[0].wrap_t == "mirror-repeat"
    ref = mat.base_color_texture
    assert ref.texcoord == 1  # the extension's texCoord overrides
    c, s = math.cos(0.3), math.sin(0.3)
    expect = np.array([[1, 0, 0.25], [0, 1, 0.5], [0, 0, 1]]) @ np.array([[c, s, 0], [-s, c, 0],
                                                                          [0, 0, 1]]) @ np.diag([2, 3, 1])
    assert np.allclose(ref.transform,
                       expect) and np.allclose(texture_transform_matrix((0.25, 0.5), 0.3, (2, 3)), expect)
    assert mat.metallic_roughness_texture.texcoord == 1
    assert mat.normal_texture.scale == 0.5 and mat.occlusion_texture.scale == 0.3
    assert mat.emissive_strength == 5 and mat.unlit and mat.double_sided
    assert mat.alpha_mode == "MASK" and mat.alpha_cutoff == 0.3
    assert mat.base_color_factor == (1, 0.5, 0.25, 1) and mat.metallic_factor == 0.2 and mat.roughness_factor == 0.7
    assert m.srgb_images() == {0, 2}
    assert "TEXTURE_TRANSFORM" in mat.features(m.meshes[0].primitives[0])


def test_vertex_colors_vec3_normalized(builder, tmp_path):
    col = builder.accessor(np.array([[255, 0, 0], [0, 255, 0], [0, 0, 51]], np.uint8), normalized=True)
    builder.triangle_mesh(COLOR_0=col)
    builder.node(mesh=0)
    p = quiet_load(builder.write(tmp_path / "col.gltf")).meshes[0].primitives[0]
    assert np.allclose(p.colors, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 0.2, 1]])


def test_mesh_quantization(builder, tmp_path):
    pos = builder.accessor(np.array([[0, 0, 0], [1000, 0, 0], [0, 1000, 0]], np.int16))
    nrm = builder.accessor(np.array([[0, 0, 127]] * 3, np.int8), normalized=True)
    uv = builder.accessor(np.array([[0, 0], [65535, 0], [0, 65535]], np.uint16), normalized=True)
    builder.add("meshes", {"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv}}]})
    builder.node(mesh=0, scale=[0.001, 0.001, 0.001])
    builder.json["extensionsUsed"] = builder.json["extensionsRequired"] = ["KHR_mesh_quantization"]
    m = load_model(builder.write(tmp_path / "quant.gltf"))
    p = m.meshes[0].primitives[0]
    assert p.positions.dtype == np.float32 and p.positions[1, 0] == 1000.0
    assert np.allclose(p.normals, [[0, 0, 1]] * 3) and np.allclose(p.texcoord0, [[0, 0], [1, 0], [0, 1]])
    assert np.allclose(m.bounds()[1], (1, 1, 0))
    # without the extension an int16 POSITION is invalid
    builder.json.pop("extensionsRequired")
    builder.json.pop("extensionsUsed")
    with pytest.raises(AssetError, match="componentType"):
        load_model(builder.write(tmp_path / "noquant.gltf"))


def test_lights_and_cameras(builder, tmp_path):
    builder.json["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1, 0.5, 0], "intensity": 20, "range": 5},
        {"type": "spot", "intensity": 3, "spot": {"innerConeAngle": 0.1, "outerConeAngle": 0.5}},
        {"type": "directional", "intensity": 2},
    ]}}
    builder.json["extensionsUsed"] = ["KHR_lights_punctual"]
    builder.add("cameras", {"type": "perspective", "perspective": {"yfov": 0.6, "znear": 0.1, "aspectRatio": 1.5}})
    builder.add("cameras", {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 1, "znear": 0.01, "zfar": 10}})
    for i in range(3):
        builder.node(translation=[i, 0, 0], extensions={"KHR_lights_punctual": {"light": i}})
    builder.node(camera=0, translation=[0, 0, 5])
    builder.node(camera=1)
    m = load_model(builder.write(tmp_path / "lc.gltf"))
    assert [li.type for li in m.lights] == ["point", "spot", "directional"]
    assert m.lights[0].range == 5 and m.lights[0].color == (1, 0.5, 0) and m.lights[1].outer_cone_angle == 0.5
    assert m.lights[2].range is None
    assert [(li, m.nodes[n].world[0, 3]) for li, n in m.light_nodes] == [(0, 0), (1, 1), (2, 2)]
    assert m.cameras[0].type == "perspective" and m.cameras[0].aspect == 1.5 and m.cameras[0].zfar is None
    assert m.cameras[1].xmag == 2 and len(m.camera_nodes) == 2
    from benzin.scene import from_gltf
    cam_i, node_i = m.camera_nodes[0]
    cam = from_gltf(m.cameras[cam_i], m.nodes[node_i].world, 1.0)
    assert np.allclose(cam.position, (0, 0, 5))


def test_extension_policy(triangle_file, tmp_path, caplog):
    b, _ = triangle_file()
    b.json["extensionsUsed"] = ["KHR_texture_basisu", "EXT_fancy"]
    b.json["extensionsRequired"] = ["KHR_texture_basisu"]
    p = b.write(tmp_path / "req.gltf")
    with pytest.raises(AssetError) as e:
        load_model(p)
    assert "KHR_texture_basisu" in str(e.value) and "/extensionsRequired/0" in str(e.value)
    assert "transcoder" in str(e.value)  # says why
    assert "req.gltf" in str(e.value)
    b.json.pop("extensionsRequired")
    with warnings.catch_warnings(record=True) as rec, caplog.at_level(logging.WARNING, logger="benzin.scene"):
        warnings.simplefilter("always")
        m = load_model(b.write(tmp_path / "opt.gltf"))
    assert not rec  # no Python warnings (two lines each on stderr), one log line per unsupported extension
    lines = [r.getMessage() for r in caplog.records if r.name == "benzin.scene"]
    assert lines == [f"{tmp_path / 'opt.gltf'}: optional extension {name} is not supported and will be ignored"
                     for name in ("KHR_texture_basisu", "EXT_fancy")]
    assert all(r.exc_info is None and r.levelno == logging.WARNING for r in caplog.records)
    assert m.warnings == lines


def _mirror_quad(builder, u_mirrored):
    pos = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    u = [1, 0, 0, 1] if u_mirrored else [0, 1, 1, 0]
    uv = [[u[0], 1], [u[1], 1], [u[2], 0], [u[3], 0]]  # v down: top of the quad is v = 0
    builder.add("images", {"uri": "data:image/png;base64," + base64.b64encode(_png_bytes()).decode()})
    builder.add("textures", {"source": 0})
    builder.add("materials", {"normalTexture": {"index": 0}})
    builder.triangle_mesh(pos, indices=[0, 1, 2, 0, 2, 3], material=0, NORMAL=[[0, 0, 1]] * 4, TEXCOORD_0=uv)
    builder.node(mesh=0)


@pytest.mark.parametrize("mirrored", [False, True])
def test_generated_tangents(builder, tmp_path, mirrored):
    _mirror_quad(builder, mirrored)
    m = load_model(builder.write(tmp_path / "tan.gltf"))
    p = m.meshes[0].primitives[0]
    assert m.tangents_generated == 1 and p.tangents.shape == (4, 4)
    assert np.allclose(np.einsum("ij,ij->i", p.tangents[:, :3], p.normals), 0, atol=1e-6)
    assert np.allclose(p.tangents[:, :3], (-1, 0, 0) if mirrored else (1, 0, 0), atol=1e-6)  # along +u
    assert np.all(p.tangents[:, 3] == (-1.0 if mirrored else 1.0))
    # bitangent = cross(n, t) * w points "up" in the image (decreasing v) in both cases
    b = np.cross(p.normals, p.tangents[:, :3]) * p.tangents[:, 3:]
    assert np.allclose(b, (0, 1, 0), atol=1e-6)


def test_progress_monotonic(triangle_file):
    _, path = triangle_file()
    seen = []
    quiet_load(path, progress=lambda f, stage: seen.append((f, stage)))
    fr = [f for f, _ in seen]
    assert fr[0] == 0.0 and fr[-1] == 1.0 and fr == sorted(fr) and all(isinstance(s, str) for _, s in seen)
