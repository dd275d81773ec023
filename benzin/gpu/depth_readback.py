"""Depth textures read back where they cannot be copied to a buffer (wgpu's OpenGL backend).

wgpu's GL backend lacks the downlevel flag DEPTH_TEXTURE_AND_BUFFER_COPIES: copy_texture_to_buffer
of a depth aspect fails validation there. A compute shader can still load the depth texture (as a
``texture_2d<f32>``: naga's GLSL has no textureLoad of depth textures) and write it to a storage
buffer, which maps; the values are the same 32-bit floats the copy gives on other backends.
"""

from __future__ import annotations

import numpy as np
import wgpu

_WGSL = """
@group(0) @binding(0) var src: texture_2d<f32>;  // a depth texture seen as unfilterable float
@group(0) @binding(1) var<storage, read_write> dst: array<f32>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3u) {
    let size = textureDimensions(src, 0);
    if (id.x < size.x && id.y < size.y) {
        dst[id.y * size.x + id.x] = textureLoad(src, vec2i(id.xy), 0).r;
    }
}
"""


def depth_copies_unsupported(device) -> bool:
    """True where a depth aspect cannot be copied to a buffer (wgpu's OpenGL backend)."""
    return "gl" in str(device.backend).lower()


def _pipeline(dev):
    bgl = dev.create_bind_group_layout(label="depth readback", entries=[
        {"binding": 0, "visibility": wgpu.ShaderStage.COMPUTE,
         "texture": {"sample_type": "unfilterable-float", "view_dimension": "2d"}},
        {"binding": 1, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "storage"}}])
    module = dev.create_shader_module(code=_WGSL, label="depth readback")
    layout = dev.create_pipeline_layout(bind_group_layouts=[bgl], label="depth readback")
    pipe = dev.create_compute_pipeline(layout=layout, compute={"module": module, "entry_point": "main"},
                                       label="depth readback")
    return pipe, bgl


def read_depth_by_compute(device, texture, layer: int = 0, mip: int = 0) -> np.ndarray:
    """(H, W) float32 depth of one mip of one layer of a depth ``GPUTexture`` (TEXTURE_BINDING usage)."""
    dev = device.wgpu
    w, h = max(int(texture.size[0]) >> mip, 1), max(int(texture.size[1]) >> mip, 1)
    pipe, bgl = device._manager("depth_readback", lambda: _pipeline(dev))
    with device.guard(f"read depth texture {getattr(texture, 'label', '')!r}"):
        out = dev.create_buffer(size=w * h * 4, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
        staging = dev.create_buffer(size=w * h * 4, usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)
        view = texture.create_view(dimension="2d", aspect="depth-only", base_mip_level=mip, mip_level_count=1,
                                   base_array_layer=layer, array_layer_count=1)
        group = dev.create_bind_group(layout=bgl, entries=[
            {"binding": 0, "resource": view},
            {"binding": 1, "resource": {"buffer": out, "offset": 0, "size": w * h * 4}}])
        enc = dev.create_command_encoder(label="read depth")
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, group)
        cp.dispatch_workgroups(-(-w // 8), -(-h // 8), 1)
        cp.end()
        enc.copy_buffer_to_buffer(out, 0, staging, 0, w * h * 4)
        dev.queue.submit([enc.finish()])
        staging.map_sync(wgpu.MapMode.READ)
        data = np.frombuffer(staging.read_mapped(copy=True), dtype=np.float32).reshape(h, w).copy()
        staging.unmap()
        staging.destroy()
        out.destroy()
    return data
