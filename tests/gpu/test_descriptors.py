"""DescriptorManager: pools, slot reuse, growth, one global bind group, WGSL lookup helpers."""

import numpy as np
import pytest
import wgpu

from benzin.errors import GpuError
from benzin.gpu.descriptors import DescriptorManager
from benzin.gpu.preprocess import preprocess


def solid(w, h, rgba):
    return np.broadcast_to(np.array(rgba, np.uint8), (h, w, 4)).copy()


def test_freed_slots_are_reused(device):
    m = DescriptorManager(device, max_pools=2)
    a, b, c = (m.allocate(4, 4, "rgba8unorm") for _ in range(3))
    assert (a.pool, b.pool, c.pool) == (0, 0, 0) and [a.layer, b.layer, c.layer] == [0, 1, 2]
    m.free(b)
    d = m.allocate(4, 4, "rgba8unorm")
    assert (d.pool, d.layer, d.id) == (b.pool, b.layer, b.id)
    with pytest.raises(GpuError, match="not allocated"):
        m.free(b)  # b's id now belongs to d: b is stale
    assert len(m) == 3


def test_pools_grow_and_keep_their_contents(device):
    m = DescriptorManager(device, max_pools=2, initial_layers=2)
    handles = []
    for k in range(5):
        h = m.allocate(4, 4, "rgba8unorm")
        m.upload(h, solid(4, 4, (10 * k, 255 - k, k, 255)))
        handles.append(h)
    pool = m.pools[0]
    assert pool.layers == 8 and len(m.pools) == 1  # 2 -> 4 -> 8
    for k, h in enumerate(handles):
        np.testing.assert_array_equal(m.read(h), solid(4, 4, (10 * k, 255 - k, k, 255)))


def test_global_bind_group_is_rebuilt_only_when_pools_change(device):
    m = DescriptorManager(device, max_pools=3, initial_layers=2)
    first = m.bind_group
    assert m.rebuild_count == 1
    h = m.allocate(4, 4, "rgba8unorm")
    assert m.bind_group is not first and m.rebuild_count == 2  # new pool
    m.allocate(4, 4, "rgba8unorm")
    m.free(h)
    m.allocate(4, 4, "rgba8unorm")
    assert m.bind_group is m.bind_group and m.rebuild_count == 2  # same pool, free layers
    m.allocate(4, 4, "rgba8unorm")  # third texture: pool grows 2 -> 4 layers
    m.bind_group
    assert m.rebuild_count == 3
    m.allocate(8, 8, "rgba8unorm")  # new shape: new pool
    m.bind_group
    m.bind_group
    assert m.rebuild_count == 4


def test_too_many_pools_is_a_clear_error(device):
    m = DescriptorManager(device, max_pools=2)
    m.allocate(4, 4, "rgba8unorm")
    m.allocate(8, 8, "rgba8unorm")
    with pytest.raises(GpuError, match="over the limit of 2"):
        m.allocate(16, 16, "rgba8unorm")
    limit = device.limits["max-sampled-textures-per-shader-stage"]
    with pytest.raises(GpuError, match="sampled textures"):
        DescriptorManager(device, max_pools=limit, reserve=4)
    from benzin.gpu.descriptors import DEFAULT_MAX_POOLS

    assert DescriptorManager(device).max_pools == min(limit - 8, DEFAULT_MAX_POOLS)


def test_unsupported_formats_are_refused(device):
    m = DescriptorManager(device, max_pools=1)
    with pytest.raises(GpuError):
        m.allocate(4, 4, "r32uint")
    with pytest.raises(GpuError):
        m.allocate(4, 4, "depth32float")


LOOKUP = """
@group(1) @binding(0) var<storage, read> ids: array<u32>;
@group(1) @binding(1) var<storage, read_write> out: array<vec4<f32>>;
@compute @workgroup_size(1) fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let id = ids[gid.x];
    let size = vec2<f32>(texture_size(id));
    let uv = (vec2<f32>(1.0, 2.0) + 0.5) / size;   // centre of texel (1, 2): filtering is exact there
    out[3u * gid.x] = load_texture(id, vec2<i32>(1, 2), 0);
    out[3u * gid.x + 1u] = sample_texture(id, uv);
    out[3u * gid.x + 2u] = vec4<f32>(size, 0.0, 0.0);
}
"""


@pytest.mark.parametrize("cases", [None, "live", "fewer"])
def test_shader_finds_textures_through_the_tables(device, cases):
    """Plain WGSL (every pool a case), and preprocessed with TEXTURE_CASES = the live pools (same result)
    or one fewer: then the last pool's texture reads as the switch's default (magenta), so the define
    really drops cases (the renderer's draws always get the live count)."""
    m = DescriptorManager(device, max_pools=4, initial_layers=2)
    handles, expect = [], []
    for k, (w, h) in enumerate([(4, 4), (8, 8), (4, 4), (8, 8), (4, 4), (16, 8)]):
        img = solid(w, h, (k * 40, 200 - k * 30, 17 * k, 255))
        img[2, 1] = (255 - k, k * 3, 128, 255)  # the texel the shader reads
        hd = m.allocate(w, h, "rgba8unorm")
        m.upload(hd, img)
        handles.append(hd)
        expect.append((img[2, 1] / 255.0, (w, h)))
    assert {(hd.pool, hd.layer) for hd in handles} == {(0, 0), (1, 0), (0, 1), (1, 1), (0, 2), (2, 0)}
    freed = m.allocate(4, 4, "rgba8unorm")
    m.free(freed)  # a freed id reads as magenta (the table entry is invalidated)
    ids = np.array([hd.id for hd in handles] + [freed.id], np.uint32)

    raw = device.wgpu
    if cases is None:
        code = m.wgsl_declarations(0) + LOOKUP
    else:
        assert m.cases == 3
        n = m.cases if cases == "live" else m.cases - 1
        src = {"t.wgsl": m.wgsl_declarations(0, cases_define=True) + LOOKUP}
        code = preprocess("t.wgsl", src.__getitem__, {"TEXTURE_CASES": n}).text
        if cases == "fewer":
            expect[5] = ((1.0, 0.0, 1.0, 1.0), (0, 0))  # pool 2 has no case: default colour and size
    own = raw.create_bind_group_layout(entries=[
        {"binding": 0, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "read-only-storage"}},
        {"binding": 1, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "storage"}}])
    pipe = raw.create_compute_pipeline(layout=raw.create_pipeline_layout(bind_group_layouts=[m.layout, own]),
                                       compute={"module": raw.create_shader_module(code=code), "entry_point": "main"})
    id_buf = raw.create_buffer_with_data(data=ids, usage=wgpu.BufferUsage.STORAGE)
    out = raw.create_buffer(size=len(ids) * 3 * 16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = raw.create_bind_group(layout=own, entries=[{"binding": 0, "resource": {"buffer": id_buf}},
                                                    {"binding": 1, "resource": {"buffer": out}}])
    enc = raw.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, m.bind_group)
    cp.set_bind_group(1, bg)
    cp.dispatch_workgroups(len(ids))
    cp.end()
    device.queues.compute.submit([enc.finish()])
    res = np.frombuffer(raw.queue.read_buffer(out), np.float32).reshape(len(ids), 3, 4)
    for k, (texel, size) in enumerate(expect):
        np.testing.assert_allclose(res[k, 0], texel, atol=1e-3, err_msg=f"load, texture {k}")
        np.testing.assert_allclose(res[k, 1], texel, atol=2e-2, err_msg=f"sample, texture {k}")
        np.testing.assert_array_equal(res[k, 2, :2], size)
    np.testing.assert_allclose(res[-1, 0], (1, 0, 1, 1))


def test_add_generates_mips(device):
    m = DescriptorManager(device, max_pools=1)
    img = np.zeros((8, 8, 4), np.uint8)
    img[..., 0] = 255
    img[::2, ::2, 1] = 255  # a quarter of the texels green: linear average 0.25
    img[..., 3] = 255
    h = m.add(img, format="rgba8unorm")
    assert h.mips == 4
    top = m.read(h, mip=3)
    assert top.shape == (1, 1, 4)
    np.testing.assert_allclose(top[0, 0], (255, 64, 0, 255), atol=1)


def test_emptied_pool_gives_back_its_texture_and_slot(device):
    """A pool whose last layer is freed is dropped: its GPU memory goes back, and the slot serves
    any shape. Kept, every texture shape a process ever showed held a slot and its memory (the
    one-call API leaked its layers; 24 shapes over a long run exhausted the pools)."""
    import gc

    import wgpu

    gc.collect()
    m = DescriptorManager(device, max_pools=1)
    base = wgpu.diagnostics.object_counts.get_dict()["Texture"]["count"]
    for size in (4, 8, 16, 32):
        h = m.allocate(size, size, "rgba8unorm")
        m.upload(h, solid(size, size, (size, 0, 0, 255)))
        np.testing.assert_array_equal(m.read(h), solid(size, size, (size, 0, 0, 255)))
        m.free(h)
        m.bind_group  # rebound to the dummy
        assert m.pools == [None]
    assert wgpu.diagnostics.object_counts.get_dict()["Texture"]["count"] == base


def test_mip_filter_between_two_mips(device):
    """A 1-texel checkerboard (mip 0: 0 or 1, mip 1: 0.5) sampled at a white texel's centre at LOD 0.5:
    trilinear ("linear") gives the mean of the two mips, 0.75; "nearest" one mip exactly (1 or 0.5). Then
    0.7 of a texel from a black one towards a white one, at LOD 0.25 (minified, mip 0 the nearest): bilinear
    in mip 0 ("nearest") 0.7, trilinear 0.65, "point" the white texel itself, 1. The renderer picks "nearest"
    on llvmpipe (render/lighting_mode.py); an unknown mode is refused."""
    m = DescriptorManager(device, max_pools=1)
    img = solid(4, 4, (0, 0, 0, 255))
    y, x = np.mgrid[0:4, 0:4]
    img[(x + y) % 2 == 0, :3] = 255
    hd = m.add(img, "rgba8unorm", generate_mips=True)
    assert hd.id == 0 and m.pools[0].mips == 3
    code = m.wgsl_declarations(0) + """
@group(1) @binding(0) var<storage, read_write> out: array<vec4<f32>>;
@compute @workgroup_size(1) fn main() {
    out[0] = sample_texture_level(0u, vec2<f32>(0.375), 0.5);
    out[1] = sample_texture_level(0u, vec2<f32>(0.3, 0.375), 0.25);
}
"""
    raw = device.wgpu
    own = raw.create_bind_group_layout(entries=[
        {"binding": 0, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "storage"}}])
    pipe = raw.create_compute_pipeline(layout=raw.create_pipeline_layout(bind_group_layouts=[m.layout, own]),
                                       compute={"module": raw.create_shader_module(code=code), "entry_point": "main"})
    got = {}
    for mode in ("linear", "nearest", "point"):
        m.mip_filter = mode
        out = raw.create_buffer(size=32, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
        bg = raw.create_bind_group(layout=own, entries=[{"binding": 0, "resource": {"buffer": out}}])
        enc = raw.create_command_encoder()
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, m.bind_group)
        cp.set_bind_group(1, bg)
        cp.dispatch_workgroups(1)
        cp.end()
        device.queues.compute.submit([enc.finish()])
        got[mode] = np.frombuffer(raw.queue.read_buffer(out), np.float32).reshape(2, 4)[:, 0].tolist()
    assert abs(got["linear"][0] - 0.75) < 0.02, got
    assert min(abs(got["nearest"][0] - 0.5), abs(got["nearest"][0] - 1.0)) < 0.01, got
    assert abs(got["nearest"][1] - 0.7) < 0.02 and abs(got["linear"][1] - 0.65) < 0.02, got
    assert abs(got["point"][1] - 1.0) < 0.01, got
    with pytest.raises(GpuError, match="mip filter"):
        m.mip_filter = "cubic"
