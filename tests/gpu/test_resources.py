"""The lead's resource layer: texture round trips, WGSL struct layout, shader cache, pipeline dedup."""

import numpy as np
import pytest
import wgpu

from benzin.errors import ShaderError
from benzin.gpu.buffer import Buffer
from benzin.gpu.layout import WgslStruct
from benzin.gpu.pipelines import COMPUTE, Binding, ComputePipelineConfig, PipelineStates
from benzin.gpu.shaders import ShaderManager
from benzin.gpu.texture import COPY_DST, COPY_SRC, SAMPLED, Texture


@pytest.mark.parametrize("fmt", ["rgba8unorm", "rgba16float", "r32float", "rgba8unorm-srgb"])
def test_texture_upload_readback_round_trip(device, fmt):
    rng = np.random.default_rng(1)
    w, h = 13, 7  # odd width: bytes_per_row padding on readback
    if fmt.startswith("rgba8"):
        data = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    elif fmt == "rgba16float":
        data = rng.normal(size=(h, w, 4)).astype(np.float16)
    else:
        data = rng.normal(size=(h, w)).astype(np.float32)
    tex = Texture(device, w, h, fmt, usage=SAMPLED | COPY_DST | COPY_SRC, label=f"rt {fmt}")
    tex.upload(data)
    back = tex.read()
    assert back.dtype == data.dtype and back.shape == data.shape
    np.testing.assert_array_equal(back, data)  # no conversion on copies, sRGB included


def test_texture_layers_and_mips_round_trip(device):
    tex = Texture(device, 8, 4, "rgba8unorm", usage=SAMPLED | COPY_DST | COPY_SRC, mips=2, layers=3,
                  dimension="2d-array")
    levels = {}
    for layer in range(3):
        for mip, (w, h) in enumerate([(8, 4), (4, 2)]):
            levels[layer, mip] = np.full((h, w, 4), 10 * layer + mip, np.uint8)
            tex.upload(levels[layer, mip], layer=layer, mip=mip)
    for (layer, mip), data in levels.items():
        np.testing.assert_array_equal(tex.read(layer=layer, mip=mip), data)


STRUCT_SHADER = """
STRUCT
@group(0) @binding(0) var<storage, read> items: array<Item>;
@group(0) @binding(1) var<storage, read_write> out: array<f32>;
@compute @workgroup_size(1) fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let it = items[gid.x];
    let o = gid.x * 6u;
    out[o] = it.pos.x + 10.0 * it.pos.y + 100.0 * it.pos.z;
    out[o + 1u] = it.w;
    out[o + 2u] = it.m[2][1];
    out[o + 3u] = (it.m * vec4<f32>(1.0, 2.0, 3.0, 4.0)).x;
    out[o + 4u] = f32(it.id);
    out[o + 5u] = it.tail;
}
"""


def test_structured_buffer_layout_matches_wgsl(device):
    dt = np.dtype([("pos", "f4", 3), ("w", "f4"), ("m", "f4", (4, 4)), ("id", "u4"), ("tail", "f4")])
    rec = np.zeros(3, dt)
    mats = [np.arange(16, dtype=np.float32).reshape(4, 4) + 100 * k for k in range(3)]
    for k in range(3):
        rec[k]["pos"] = (1 + k, 2, 3)
        rec[k]["w"] = 0.5 + k
        rec[k]["m"] = mats[k].T  # (columns, rows): WGSL m[c][r] == M[r, c]
        rec[k]["id"] = 7 + k
        rec[k]["tail"] = -1.0 - k
    buf, struct = Buffer.from_structured(device, rec, label="item")
    struct = WgslStruct("Item", struct.fields)
    assert struct.dtype.fields["w"][1] == 12  # f32 packed after vec3 in its 16 bytes
    assert struct.dtype.fields["m"][1] == 16 and struct.dtype.fields["id"][1] == 80
    assert struct.size == 96
    raw = device.wgpu
    module = raw.create_shader_module(code=STRUCT_SHADER.replace("STRUCT", struct.wgsl))
    pipe = raw.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    out = Buffer(device, 3 * 6 * 4, wgpu.BufferUsage.STORAGE, label="out")
    bg = raw.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=[
        {"binding": 0, "resource": buf.binding()}, {"binding": 1, "resource": out.binding()}])
    enc = raw.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups(3)
    cp.end()
    device.submit([enc.finish()])
    got = out.read(np.float32).reshape(3, 6)
    for k in range(3):
        M = mats[k]
        expect = [(1 + k) + 20 + 300, 0.5 + k, M[1, 2], (M @ np.array([1, 2, 3, 4], np.float32))[0], 7 + k, -1.0 - k]
        np.testing.assert_allclose(got[k], expect, rtol=1e-6)


GOOD = "@compute @workgroup_size(1) fn main() { }\n"


def test_shader_cache_hits(device, tmp_path):
    (tmp_path / "a.wgsl").write_text("#include \"lib.wgsl\"\n" + GOOD)
    (tmp_path / "lib.wgsl").write_text("fn helper() -> f32 { return VALUE; }\n")
    sm = ShaderManager(device, roots=[tmp_path])
    m1 = sm.module("a.wgsl", {"VALUE": "1.0"})
    m2 = sm.module("a.wgsl", {"VALUE": "1.0"})
    m3 = sm.module("a.wgsl", {"VALUE": "2.0"})
    assert m1 is m2 and m3 is not m1
    assert sm.stats["hits"] == 1 and sm.stats["misses"] == 2 and sm.stats["preprocessed"] == 2


def test_bad_wgsl_is_reported_at_its_own_file_and_line(device, tmp_path):
    (tmp_path / "main.wgsl").write_text("// main\n#include \"broken.wgsl\"\n" + GOOD)
    (tmp_path / "broken.wgsl").write_text("fn ok() -> f32 { return 1.0; }\n\nfn "
                                          "bad() -> f32 { return undefined_name; }\n")
    sm = ShaderManager(device, roots=[tmp_path])
    with pytest.raises(ShaderError) as info:
        sm.module("main.wgsl")
    err = info.value
    assert err.file.endswith("broken.wgsl") and err.line == 3, str(err)
    assert str(err).startswith(f"{err.file}:3:")


def test_pipeline_configs_are_deduplicated(device):
    device.shaders.register("test_dedup.wgsl", "@group(0) @binding(0) var<storage, read_write> d: array<u32>;\n"
                            "@compute @workgroup_size(1) fn main() { d[0] = D; }\n")
    states = PipelineStates(device)
    # (COMPUTE visibility: the default ALL_STAGES makes a writable storage binding need vertex-writable-storage)
    groups = ((Binding(0, "storage", COMPUTE),),)
    a = ComputePipelineConfig("test_dedup.wgsl", defines=(("D", "1u"),), groups=groups, label="first")
    b = ComputePipelineConfig("test_dedup.wgsl", defines=(("D", "1u"),), groups=((Binding(0, "storage", COMPUTE),),),
                              label="other label")
    c = ComputePipelineConfig("test_dedup.wgsl", defines=(("D", "2u"),), groups=groups)
    assert a == b and hash(a) == hash(b)
    pa, pb, pc = states.get(a), states.get(b), states.get(c)
    assert pa is pb and pc is not pa
    assert states.created == 2 and states.count == 2
    assert states.bind_group_layout(groups[0]) is states.bind_group_layout((Binding(0, "storage", COMPUTE),))
