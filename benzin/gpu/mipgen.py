"""Mip generation by a render pass per (layer, mip): a 2x2 box filter in linear space."""

from __future__ import annotations

from ..errors import GpuError
from .pipelines import FRAGMENT, Binding, ColorTarget, RenderPipelineConfig
from .texture import TARGET

_GROUP = (Binding(0, "unfilterable-texture", FRAGMENT),)


def generate_mips(device, texture):
    """Fill mips 1..N-1 of every layer of ``texture`` from mip 0 (needs RENDER_ATTACHMENT usage)."""
    if texture.mips <= 1:
        return
    if not texture.usage & TARGET:
        raise GpuError(f"texture {texture.label!r}: mip generation needs RENDER_ATTACHMENT usage")
    config = RenderPipelineConfig(shader="gpu_mipgen.wgsl", targets=(ColorTarget(texture.format),), groups=(_GROUP,), label="mipgen")
    pipeline = device.pipelines.get(config)
    layout = device.pipelines.bind_group_layout(_GROUP)
    enc = device.wgpu.create_command_encoder(label=f"mipgen {texture.label}")
    for layer in range(texture.layers):
        for level in range(1, texture.mips):
            src = texture.view("2d", base_mip=level - 1, mip_count=1, base_layer=layer, layer_count=1)
            dst = texture.view("2d", base_mip=level, mip_count=1, base_layer=layer, layer_count=1)
            bg = device.wgpu.create_bind_group(layout=layout, entries=[{"binding": 0, "resource": src}])
            rp = enc.begin_render_pass(color_attachments=[{"view": dst, "load_op": "clear", "store_op": "store", "clear_value": (0, 0, 0, 0)}])
            rp.set_pipeline(pipeline)
            rp.set_bind_group(0, bg)
            rp.draw(3)
            rp.end()
    with device.guard(f"generate mips of {texture.label!r}"):
        device.wgpu.queue.submit([enc.finish()])
