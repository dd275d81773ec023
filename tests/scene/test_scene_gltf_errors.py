"""Bad input: every failure is an AssetError naming the file, the pointer/offset and the cause."""

import json
import struct
import time

import numpy as np
import pytest

from benzin.errors import AssetError
from benzin.scene import load_model


def refuse(path, where, cause=None):
    with pytest.raises(AssetError) as e:
        load_model(path)
    msg = str(e.value)
    assert path.name in msg, msg
    assert where in msg, msg
    if cause:
        assert cause in msg, msg
    return e.value


def test_invalid_json(tmp_path):
    p = tmp_path / "bad.gltf"
    p.write_text('{"asset": {"version": "2.0"},, }')
    refuse(p, "byte 29", "invalid JSON")


def test_glb_header_and_chunks(triangle_file, tmp_path):
    _, good = triangle_file(mode="glb", name="good.glb")
    data = good.read_bytes()
    cases = {
        "magic.glb": (b"glTX" + data[4:], "byte 0", "magic"),
        "length.glb": (data[:8] + struct.pack("<I", len(data) + 4) + data[12:], "byte 8", "length"),
        "version.glb": (data[:4] + struct.pack("<I", 1) + data[8:], "byte 4", "version"),
        "chunk.glb": (data[:12] + struct.pack("<I", 10**6) + data[16:], "byte 12", "chunk length"),
        "truncated.glb": (data[:12] + data[12:18] and struct.pack("<4sII", b"glTF", 2, 18) + data[12:18],
                          "byte 12", "truncated"),
        "firstchunk.glb": (data[:16] + struct.pack("<I", 0x004E4942) + data[20:], "byte 12", "JSON"),
        "tiny.glb": (b"glTF\x02\x00", "byte 0", "12 bytes"),
    }
    for name, (raw, where, cause) in cases.items():
        p = tmp_path / name
        p.write_bytes(raw)
        refuse(p, where, cause)


def test_missing_and_short_buffers(triangle_file, tmp_path):
    b, p = triangle_file()
    p.with_suffix(".bin").unlink()
    refuse(p, "/buffers/0/uri", "not found")
    b, p = triangle_file(name="short.gltf")
    p.with_suffix(".bin").write_bytes(b"\0" * 8)
    refuse(p, "/buffers/0/byteLength", "8 bytes")
    b, p = triangle_file(mode="glb", name="nobin.glb")
    b.byte_length = 10**6
    refuse(b.write(tmp_path / "nobin.glb", "glb"), "/buffers/0/byteLength", "GLB BIN chunk")


def test_accessor_out_of_bounds(triangle_file, tmp_path):
    b, _ = triangle_file()
    b.json["accessors"][0]["count"] = 4
    refuse(b.write(tmp_path / "oob.gltf"), "/accessors/0/count", "out of bounds")
    b.json["accessors"][0]["count"] = 3
    b.json["bufferViews"][0]["byteLength"] = 10**6
    refuse(b.write(tmp_path / "bv.gltf"), "/bufferViews/0/byteLength", "exceeds buffer")


@pytest.mark.parametrize("with_view", [True, False])
def test_huge_count_refused_instantly(triangle_file, tmp_path, with_view):
    b, _ = triangle_file()
    b.json["accessors"][0]["count"] = 10**12
    if not with_view:
        del b.json["accessors"][0]["bufferView"]
    p = b.write(tmp_path / "huge.gltf")
    t0 = time.perf_counter()
    refuse(p, "/accessors/0/count")
    assert time.perf_counter() - t0 < 1.0


def test_index_past_vertex_count(triangle_file, tmp_path):
    b, _ = triangle_file()
    acc = b.json["meshes"][0]["primitives"][0]["indices"]
    off = b.json["bufferViews"][b.json["accessors"][acc]["bufferView"]]["byteOffset"]
    b.bin[off: off + 2] = struct.pack("<H", 7)
    refuse(b.write(tmp_path / "idx.gltf"), f"/accessors/{acc}", "past the vertex count")


def test_node_cycles(triangle_file, tmp_path):
    b, _ = triangle_file()
    b.json["nodes"] = [{"children": [1]}, {"children": [2]}, {"children": [0]}]
    refuse(b.write(tmp_path / "cycle.gltf"), "/nodes/", "cycle")
    b.json["nodes"] = [{"children": [0]}]
    refuse(b.write(tmp_path / "self.gltf"), "/nodes/0/children/0", "cycle")
    b.json["nodes"] = [{"children": [2]}, {"children": [2]}, {}]
    refuse(b.write(tmp_path / "twoparents.gltf"), "/nodes/1/children/0", "more than one parent")


def _png_uri():
    import base64
    import io

    import imageio.v3 as iio

    buf = io.BytesIO()
    iio.imwrite(buf, np.zeros((1, 1, 3), np.uint8), extension=".png")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _with_texture(b, uri=None):
    b.json["images"] = [{"uri": uri or _png_uri()}]
    b.json["textures"] = [{"source": 0, "sampler": 0}]
    b.json["samplers"] = [{}]
    b.json["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    b.json["meshes"][0]["primitives"][0]["material"] = 0


REFS = {
    "mesh": (lambda j: j["nodes"][0].update(mesh=5), "/nodes/0/mesh"),
    "material": (lambda j: j["meshes"][0]["primitives"][0].update(material=3), "/meshes/0/primitives/0/material"),
    "texture": (lambda j: j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].update(index=9),
                "/materials/0/pbrMetallicRoughness/baseColorTexture/index"),
    "image": (lambda j: j["textures"][0].update(source=4), "/textures/0/source"),
    "sampler": (lambda j: j["textures"][0].update(sampler=2), "/textures/0/sampler"),
    "accessor": (lambda j: j["meshes"][0]["primitives"][0]["attributes"].update(POSITION=42),
                 "/meshes/0/primitives/0/attributes/POSITION"),
    "bufferView": (lambda j: j["accessors"][0].update(bufferView=17), "/accessors/0/bufferView"),
    "buffer": (lambda j: j["bufferViews"][0].update(buffer=3), "/bufferViews/0/buffer"),
    "child node": (lambda j: j["nodes"][0].update(children=[8]), "/nodes/0/children/0"),
    "scene node": (lambda j: j["scenes"][0].update(nodes=[0, 6]), "/scenes/0/nodes/1"),
    "scene": (lambda j: j.update(scene=3), "/scene"),
    "negative index": (lambda j: j["nodes"][0].update(mesh=-1), "/nodes/0/mesh"),
    "camera": (lambda j: j["nodes"][0].update(camera=0), "/nodes/0/camera"),
}


@pytest.mark.parametrize("kind", sorted(REFS))
def test_unresolved_references(triangle_file, tmp_path, kind):
    b, _ = triangle_file()
    _with_texture(b)
    mutate, where = REFS[kind]
    mutate(b.json)
    err = refuse(b.write(tmp_path / f"ref_{kind.replace(' ', '_')}.gltf"), where)
    assert "out of range" in err.cause or "invalid" in err.cause or "image" in err.cause


def test_undecodable_image(triangle_file, tmp_path):
    """The validator only warns about an image that does not decode: the model loads with one
    warning line and renders without that texture. A missing file is still refused."""
    import warnings

    b, _ = triangle_file()
    _with_texture(b, "data:image/png;base64,AAAA")
    model = load_model(b.write(tmp_path / "img.gltf"))
    messages = model.warnings
    assert len(messages) == 1 and "/images/0 could not be decoded" in messages[0], messages
    assert model.images == [None] and model.materials[0].base_color_texture is None
    b.json["images"] = [{"uri": "missing.png"}]
    refuse(b.write(tmp_path / "img2.gltf"), "/images/0/uri", "not found")


@pytest.mark.parametrize("version", ["1.0", "3.0", "two"])
def test_unknown_major_version(triangle_file, tmp_path, version):
    b, _ = triangle_file()
    b.json["asset"]["version"] = version
    refuse(b.write(tmp_path / "ver.gltf"), "/asset/version")


def test_missing_asset(triangle_file, tmp_path):
    b, _ = triangle_file()
    del b.json["asset"]
    refuse(b.write(tmp_path / "noasset.gltf"), "/asset", "missing")


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_nan_inf_positions(builder, tmp_path, bad):
    builder.triangle_mesh([[0, 0, 0], [1, bad, 0], [0, 1, 0]])
    builder.node(mesh=0)
    refuse(builder.write(tmp_path / "nan.gltf"), "/accessors/0", "NaN/Inf")


def test_wrong_types_in_json(triangle_file, tmp_path):
    b, _ = triangle_file()
    b.json["accessors"][0]["count"] = "three"
    refuse(b.write(tmp_path / "type.gltf"), "/accessors/0/count", "expected int")
    b.json["accessors"][0]["count"] = 3
    b.json["nodes"][0]["translation"] = [0, 0]
    refuse(b.write(tmp_path / "trs.gltf"), "/nodes/0/translation", "3 finite numbers")
    b.json["nodes"] = {"not": "a list"}
    refuse(b.write(tmp_path / "nodes.gltf"), "/nodes", "array")


def test_catch_all_wraps_unexpected(triangle_file, monkeypatch):
    _, p = triangle_file(name="boom.gltf")
    import benzin.scene.gltf.loader as loader

    def boom(*a, **k):
        raise RuntimeError("kaboom")

    monkeypatch.setattr(loader, "parse_lights", boom)
    with pytest.raises(AssetError, match="boom.gltf.*kaboom"):
        load_model(p)


def test_load_model_dispatch_errors(tmp_path):
    (tmp_path / "x.fbx").write_text("nope")
    with pytest.raises(AssetError, match="x.fbx.*extension"):
        load_model(tmp_path / "x.fbx")
    with pytest.raises(AssetError, match="gone.glb.*not found"):
        load_model(tmp_path / "gone.glb")


def test_fuzzed_glb_never_raw_exceptions(triangle_file, tmp_path):
    """Random truncations and byte flips only ever give a Model or an AssetError (never a hang)."""
    _, good = triangle_file(mode="glb", name="fuzz.glb")
    data = bytearray(good.read_bytes())
    rng = np.random.default_rng(0)
    p = tmp_path / "f.glb"
    t0 = time.perf_counter()
    for i in range(300):
        d = bytearray(data)
        if i % 3 == 0:
            d = d[: rng.integers(0, len(d))]
        else:
            for _ in range(rng.integers(1, 4)):
                d[rng.integers(0, len(d))] = rng.integers(0, 256)
        p.write_bytes(bytes(d))
        try:
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                load_model(p)
        except AssetError as e:
            assert "f.glb" in str(e)
    assert time.perf_counter() - t0 < 30
