"""pygltflib as the importer's loader of record, and benzin's checks around its leniency."""

import struct
import warnings

import pygltflib
import pytest

from benzin.errors import AssetError
from benzin.scene import load_model
from benzin.scene.gltf.container import read_document


def refuse(path, where, cause=None):
    with pytest.raises(AssetError) as e:
        load_model(path)
    msg = str(e.value)
    assert path.name in msg and where in msg, msg
    if cause:
        assert cause in msg, msg
    return e.value


@pytest.mark.parametrize("name", ["Box", "ToyCar", "SimpleSparseAccessor", "DamagedHelmet"])
def test_same_model_as_pygltflib_load(sample, name):
    """Document.gltf is exactly what pygltflib's own GLTF2.load builds (JSON model and BIN blob)."""
    path = sample(name)
    doc = read_document(path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = pygltflib.GLTF2.load(str(path))
    assert isinstance(doc.gltf, pygltflib.GLTF2)
    assert doc.gltf.to_json() == ref.to_json()
    blob = doc.gltf.binary_blob()
    if ref.binary_blob() is None:
        assert blob is None
    else:
        assert isinstance(blob, memoryview)  # a view of the file bytes: no copy, no base64
        assert bytes(blob) == ref.binary_blob()


def test_typed_model_is_used(triangle_file):
    b, p = triangle_file(mode="glb", name="typed.glb")
    doc = read_document(p)
    assert isinstance(doc.gltf.buffers[0], pygltflib.Buffer) and doc.gltf.buffers[0].uri is None
    assert isinstance(doc.gltf.meshes[0].primitives[0].attributes, pygltflib.Attributes)
    assert doc.json["buffers"][0] == {"byteLength": doc.gltf.buffers[0].byteLength}


def test_no_library_warnings_leak(triangle_file, tmp_path):
    b, _ = triangle_file()
    del b.json["scene"]  # GLTF2.scene = None in a non-Optional field: dataclasses-json warns
    b.json["extras"] = "legal: extras may be any JSON value"  # pygltflib crashes on non-objects
    b.json["nodes"][0]["extras"] = [1, 2]
    for mode in ("gltf", "glb"):
        p = b.write(tmp_path / f"quiet.{mode}", mode)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model = load_model(p)
        assert not caught and model.warnings == []
        assert len(model.instances) == 1


@pytest.mark.parametrize(
    "mutate, where, cause",
    [
        (lambda j: j["accessors"][0].update(count=3.5), "/accessors/0/count", "expected int"),  # int(3.5) = 3
        (lambda j: j["accessors"][0].update(count=True), "/accessors/0/count", "expected int"),
        (lambda j: j["accessors"][0].update(type=3), "/accessors/0/type", "expected str"),  # str(3)
        (lambda j: j.update(images=[{"uri": 5}]), "/images/0/uri", "expected str"),
        (lambda j: j.update(materials=[{"doubleSided": "no"}]), "/materials/0/doubleSided", "expected bool"),
        (lambda j: j["asset"].pop("version"), "/asset/version", "missing"),  # pygltflib defaults "2.0"
        (lambda j: j["meshes"][0].update(primitives={"0": {}}), "/meshes/0/primitives", "array"),
        (lambda j: j["meshes"][0]["primitives"][0].update(attributes=[0]),
         "/meshes/0/primitives/0/attributes", "object"),
        (lambda j: j["meshes"][0]["primitives"][0]["attributes"].update(self=0),
         "/meshes/0/primitives/0/attributes/self", "semantic"),
        (lambda j: j["nodes"][0].update(extensions=[]), "/nodes/0/extensions", "object"),
        (lambda j: j.update(extensionsUsed="KHR_materials_unlit"), "/extensionsUsed", "array"),
        (lambda j: j.update(extensionsRequired=[7]), "/extensionsRequired/0", "expected str"),
        (lambda j: j.update(scene="0"), "/scene", "expected int"),
        (lambda j: j.update(scenes=[{"nodes": [0.25]}]), "/scenes/0/nodes/0", "expected int"),
    ],
)
def test_pygltflib_coercions_refused(triangle_file, tmp_path, mutate, where, cause):
    """Values dataclasses-json would coerce, default or choke on are AssetErrors with a pointer."""
    b, _ = triangle_file()
    mutate(b.json)
    refuse(b.write(tmp_path / "coerce.gltf"), where, cause)


def test_glb_unknown_chunk_ignored_silently(triangle_file, tmp_path):
    _, p = triangle_file(mode="glb", name="extra.glb")
    data = p.read_bytes() + struct.pack("<4sI", b"\x04\x00\x00\x00", 0x12345678) + b"abcd"
    p.write_bytes(data[:8] + struct.pack("<I", len(data)) + data[12:])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = load_model(p)
    assert not caught and len(model.meshes) == 1


def test_integer_written_as_float_read_with_one_warning(triangle_file, tmp_path):
    """The glTF validator only warns about ``1.0`` where an integer is due: read it, say so once."""
    b, _ = triangle_file()
    b.json["accessors"][0]["count"] = 3.0
    b.json["scenes"][0]["nodes"] = [0.0]
    b.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 0.0
    model = load_model(b.write(tmp_path / "floatint.gltf"))
    assert len(model.warnings) == 1 and "3 integer properties are written as floats" in model.warnings[0]
    assert "/accessors/0/count = 3.0" in model.warnings[0]
    assert model.meshes[0].primitives[0].vertex_count == 3 and len(model.instances) == 1
