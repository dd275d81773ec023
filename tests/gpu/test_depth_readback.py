"""Depth textures read back on every backend (GL cannot copy depth to buffers: depth_readback.py).

A triangle whose depth is a known plane in NDC is drawn into a depth32float texture; every pixel
centre's depth read back must equal that plane, float64, within 1e-6 (depth32float interpolation).
"""

import numpy as np
import pytest
import wgpu

pytestmark = pytest.mark.gpu

Z0, Z1, Z2 = 0.1, 0.9, 0.5  # depth at NDC (-1, -1), (3, -1), (-1, 3)
WGSL = f"""
@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {{
    var p = array<vec3f, 3>(vec3f(-1.0, -1.0, {Z0}), vec3f(3.0, -1.0, {Z1}), vec3f(-1.0, 3.0, {Z2}));
    return vec4f(p[i], 1.0);
}}
"""


def plane_depth(w, h):
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = 1 - (np.arange(h) + 0.5) / h * 2
    xx, yy = np.meshgrid(x, y)
    return Z0 + (xx + 1) / 4 * (Z1 - Z0) + (yy + 1) / 4 * (Z2 - Z0)


def draw_depth(device, w, h):
    from benzin.gpu.texture import Texture

    tex = Texture(device, w, h, "depth32float",
                  usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.TEXTURE_BINDING
                  | wgpu.TextureUsage.COPY_SRC, label="depth plane")
    raw = device.wgpu
    module = raw.create_shader_module(code=WGSL)
    pipe = raw.create_render_pipeline(
        layout=raw.create_pipeline_layout(bind_group_layouts=[]), vertex={"module": module, "entry_point": "vs"},
        primitive={"topology": "triangle-list"}, fragment=None,
        depth_stencil={"format": "depth32float", "depth_write_enabled": True, "depth_compare": "always"})
    enc = raw.create_command_encoder()
    rp = enc.begin_render_pass(color_attachments=[], depth_stencil_attachment={
        "view": tex.view(), "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "store"})
    rp.set_pipeline(pipe)
    rp.draw(3)
    rp.end()
    raw.queue.submit([enc.finish()])
    return tex


def test_depth_texture_reads_back_its_plane(device):
    tex = draw_depth(device, 37, 23)  # odd sizes: no row padding hides an indexing error
    d = tex.read()
    assert d.shape == (23, 37) and d.dtype == np.float32
    assert np.abs(d - plane_depth(37, 23)).max() <= 1e-6


def test_compute_read_equals_the_copy(device):
    """The GL route (a compute shader's loads) gives what the copy gives, where both exist."""
    from benzin.gpu.depth_readback import depth_copies_unsupported, read_depth_by_compute

    tex = draw_depth(device, 16, 9)
    d = read_depth_by_compute(device, tex.wgpu)
    assert np.abs(d - plane_depth(16, 9)).max() <= 1e-6
    if not depth_copies_unsupported(device):
        assert np.array_equal(d, tex.read())
