"""Hostile files (issue 11): no reads outside the model's folder, bounded memory, lenient where the
glTF validator only warns. Every refusal is one AssetError naming the file and the place."""

import os
import struct
import tracemalloc

import numpy as np
import pytest

from benzin.errors import AssetError
from benzin.scene import load_model


def refuse(path, where, cause, **kw):
    with pytest.raises(AssetError) as e:
        load_model(path, **kw)
    msg = str(e.value)
    assert path.name in msg and where in msg and cause in msg, msg
    return e.value


def load_warned(path, **kw):
    """(model, its warnings): what was tolerated, one line each (logged and in Model.warnings)."""
    model = load_model(path, **kw)
    return model, list(model.warnings)


# --- item 1: URIs stay inside the model's folder ------------------------------------------------
@pytest.fixture
def outside(tmp_path):
    """(model folder, a 'secret' 64-byte file beside it, outside the folder)."""
    folder = tmp_path / "model"
    folder.mkdir()
    secret = tmp_path / "secret.bin"
    secret.write_bytes(np.arange(16, dtype=np.float32).tobytes())
    return folder, secret


@pytest.mark.parametrize("uri", ["../secret.bin", "..%2Fsecret.bin", "sub/../../secret.bin", "ABSOLUTE", "link.bin"])
def test_buffer_uri_outside_the_folder_is_refused(triangle_file, outside, uri):
    folder, secret = outside
    (folder / "sub").mkdir()
    os.symlink(secret, folder / "link.bin")
    b, _ = triangle_file()
    uri = str(secret) if uri == "ABSOLUTE" else uri
    b.json["buffers"] = [{"byteLength": 36, "uri": uri}]
    b.json["bufferViews"] = [{"buffer": 0, "byteLength": 36}]
    b.json["accessors"] = [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]
    del b.json["meshes"][0]["primitives"][0]["indices"]
    p = folder / "escape.gltf"
    p.write_text(__import__("json").dumps(b.json))
    err = refuse(p, "/buffers/0/uri", "absolute" if uri == str(secret) else "outside the model's folder")
    assert "--allow-outside-assets" in err.cause
    model = load_model(p, allow_outside=True)  # the caller's explicit opt-in
    assert np.allclose(model.meshes[0].primitives[0].positions.reshape(-1), np.arange(9))


@pytest.mark.parametrize("special", ["fifo", "folder", "device"])
def test_only_regular_files_are_read(triangle_file, tmp_path, special):
    """A FIFO used to block forever and /dev/zero to grow memory without bound."""
    b, p = triangle_file()
    target = {"fifo": "pipe.png", "folder": "dir.png", "device": "/dev/zero"}[special]
    if special == "fifo":
        os.mkfifo(tmp_path / target)
    elif special == "folder":
        (tmp_path / target).mkdir()
    b.json["images"] = [{"uri": target}]
    b.json["textures"] = [{"source": 0}]
    b.json["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    b.json["meshes"][0]["primitives"][0]["material"] = 0
    p = b.write(tmp_path / f"special_{special}.gltf")
    cause = {"fifo": "is a FIFO", "folder": "is a folder", "device": "is a device"}[special]
    refuse(p, "/images/0/uri", cause, allow_outside=True)


def test_model_path_itself_must_be_a_regular_file(tmp_path):
    os.mkfifo(tmp_path / "pipe.glb")
    refuse(tmp_path / "pipe.glb", "", "is a FIFO")
    (tmp_path / "dir.gltf").mkdir()
    refuse(tmp_path / "dir.gltf", "", "is a folder")
    os.symlink(tmp_path / "loop.glb", tmp_path / "loop.glb")
    refuse(tmp_path / "loop.glb", "", "symlink loop")


# --- item 3 and the memory budget -----------------------------------------------------------------
def test_budget_is_per_file_and_checked_before_allocating(builder, tmp_path):
    """Accessors without a bufferView are zeros of any count: each 18 MiB here, fine alone, but the
    three primitives ask for about 126 MiB. With a 64 MiB budget the file is refused, having
    allocated about the budget (tracemalloc sees numpy's allocations; small temporaries such as
    the NaN check's masks are not charged, hence the 25 % slack)."""
    count = 3 << 19
    for m in range(3):
        pos = builder.add("accessors", {"componentType": 5126, "count": count, "type": "VEC3"})
        nrm = builder.add("accessors", {"componentType": 5126, "count": count, "type": "VEC3"})
        builder.add("meshes", {"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm}}]})
        builder.node(mesh=m)
    p = builder.write(tmp_path / "zeros.gltf")
    tracemalloc.start()
    try:
        err = refuse(p, "/accessors/", "over the limit of 64.0 MiB", max_decoded_bytes=64 << 20)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "max_decoded_bytes" in err.cause
    assert peak < 1.25 * (64 << 20), peak
    assert load_model(p, max_decoded_bytes=256 << 20).unique_triangle_count == 3 * count // 3


def test_budget_from_the_environment(triangle_file, monkeypatch):
    _, p = triangle_file()
    monkeypatch.setenv("BENZIN_MAX_DECODED_BYTES", "100")
    refuse(p, "", "over the limit of 100 bytes")
    monkeypatch.setenv("BENZIN_MAX_DECODED_BYTES", "lots")
    with pytest.raises(Exception, match="BENZIN_MAX_DECODED_BYTES"):
        load_model(p)


def _gif(width, height, frames=2) -> bytes:
    """A GIF89a whose logical screen is width x height, with ``frames`` 1x1 frames (a few bytes)."""
    out = b"GIF89a" + struct.pack("<HHBBB", width, height, 0x80, 0, 0) + b"\x00\x00\x00\xff\xff\xff"
    for _ in range(frames):
        out += b"\x21\xf9\x04\x00\x01\x00\x00\x00"  # graphic control: 1/100 s
        out += b"\x2c" + struct.pack("<HHHHB", 0, 0, 1, 1, 0) + b"\x02\x02\x44\x01\x00"
    return out + b"\x3b"


def test_gif_canvas_checked_before_decoding(triangle_file, tmp_path):
    """An animated GIF was decoded frame by frame at full canvas size before any size check
    (62 kB -> 96 GB). Its canvas is now read from the header and charged first."""
    b, _ = triangle_file()
    (tmp_path / "bomb.gif").write_bytes(_gif(4096, 4096, frames=40))
    b.json["images"] = [{"uri": "bomb.gif"}]
    p = b.write(tmp_path / "gif.gltf")
    tracemalloc.start()
    try:
        refuse(p, "/images/0", "4096x4096 image", max_decoded_bytes=32 << 20)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 8 << 20, peak
    (tmp_path / "small.gif").write_bytes(_gif(64, 32))
    b.json["images"] = [{"uri": "small.gif"}]
    model = load_model(b.write(tmp_path / "gif2.gltf"))
    assert model.images[0].pixels.shape == (32, 64, 4)  # the first frame only


def test_same_image_listed_many_times_is_decoded_once(triangle_file, tmp_path):
    b, _ = triangle_file()
    from PIL import Image

    Image.fromarray(np.full((8, 8, 3), 90, np.uint8)).save(tmp_path / "t.png")
    b.json["images"] = [{"uri": "t.png"} for _ in range(20)]
    model = load_model(b.write(tmp_path / "many.gltf"))
    assert len(model.images) == 20 and all(img.pixels is model.images[0].pixels for img in model.images)


# --- item 13: what the glTF validator only warns about loads with one warning ----------------------
def test_glb_trailing_bytes_load_with_a_warning(triangle_file):
    _, p = triangle_file(mode="glb", name="trailing.glb")
    p.write_bytes(p.read_bytes() + b"\0" * 10)
    model, caught = load_warned(p)
    assert len(caught) == 1 and "10 bytes after the GLB's declared length" in caught[0]
    assert len(model.instances) == 1
    data = p.read_bytes()
    p.write_bytes(data[:8] + struct.pack("<I", len(data) + 4) + data[12:])
    refuse(p, "byte 8", "more than the file size")


def repack_glb(path, mutate):
    """Rewrite a GLB with ``mutate(json)`` applied to its JSON chunk (the BIN chunk kept)."""
    import json

    data = path.read_bytes()
    jlen = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + jlen])
    mutate(doc)
    js = json.dumps(doc).encode()
    js += b" " * ((-len(js)) % 4)
    rest = data[20 + jlen:]
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + rest
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
    return path


def test_unused_buffer_without_data_loads_with_a_warning(triangle_file):
    _, p = triangle_file(mode="glb", name="unused.glb")
    repack_glb(p, lambda j: j["buffers"].append({"byteLength": 16}))
    model, caught = load_warned(p)
    assert caught == [f"{p}: /buffers/1 has neither a uri nor a GLB BIN chunk and is unused; ignored"]

    def use_it(j):
        j["bufferViews"].append({"buffer": 1, "byteLength": 16})
        view = len(j["bufferViews"]) - 1
        j["accessors"].append({"bufferView": view, "componentType": 5126, "count": 3, "type": "VEC2"})
        j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = len(j["accessors"]) - 1

    refuse(repack_glb(p, use_it), "/buffers/1", "no uri and there is no GLB BIN chunk")


@pytest.mark.parametrize("count", [1, 2])
def test_primitive_with_fewer_than_three_vertices_is_skipped(builder, tmp_path, count):
    """It crashed ``inspect`` and ``render`` (bounds of an empty array); now one warning line."""
    builder.triangle_mesh(positions=np.zeros((count, 3)) + [[0.5, 0, 0]])
    builder.node(mesh=0)
    model, caught = load_warned(builder.write(tmp_path / "tiny.gltf"))
    assert any("no complete triangle; skipped" in w for w in caught), caught
    assert model.meshes[0].primitives == [] and model.triangle_count == 0
    lo, hi = model.bounds()
    assert np.all(lo == 0) and np.all(hi == 0)


def _instanced(builder, tmp_path, count):
    """A few hundred bytes: one triangle, one node with ``count`` EXT_mesh_gpu_instancing instances
    whose TRANSLATION accessor has no bufferView (zeros)."""
    builder.triangle_mesh()
    acc = builder.add("accessors", {"componentType": 5126, "count": count, "type": "VEC3"})
    builder.node(mesh=0, extensions={"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": acc}}})
    builder.json["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
    return builder.write(tmp_path / f"inst{count}.gltf")


def test_gpu_instancing_is_one_array_not_an_object_per_instance(builder, tmp_path):
    """2M instances made 2M Python objects (> 120 s for a 397-byte file); now one (N, 4, 4) array,
    and the decode budget bounds N."""
    p = _instanced(builder, tmp_path, 200_000)
    model = load_model(p)
    assert len(model.instances) == 1 and model.instance_count == 200_000 and model.triangle_count == 200_000
    assert model.instances[0].matrices().shape == (200_000, 4, 4)
    lo, hi = model.bounds()
    assert np.allclose(lo, 0) and np.allclose(hi, [1, 1, 0])
    refuse(_instanced(type(builder)(), tmp_path, 2_000_000), "/nodes/0/extensions/EXT_mesh_gpu_instancing",
           "2000000 instance matrices", max_decoded_bytes=256 << 20)


def test_instance_matrices_are_charged_before_their_float64_copies(builder, tmp_path):
    """4M instances whose TRANSLATION is zeros: the 48 MiB float32 column fits a 64 MiB budget, the
    matrices do not. The float64 copy of the column (96 MiB) used to be made before the matrices were
    charged, so the refusal came after allocating over twice the budget (the fuzz run's tiny files with
    16M instances peaked at 430 MiB for a 384 MiB budget); now the charge comes first."""
    p = _instanced(builder, tmp_path, 1 << 22)
    tracemalloc.start()
    try:
        refuse(p, "/nodes/0/extensions/EXT_mesh_gpu_instancing", "4194304 instance matrices",
               max_decoded_bytes=64 << 20)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1.25 * (64 << 20), peak
