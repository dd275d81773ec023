"""Reading a cube texture back to numpy by sampling it (works where cube copies do not: wgpu's GL)."""

from __future__ import annotations

import numpy as np

from ...gpu.bindings import Group, ShaderLayout, Slot
from ...gpu.buffer import STORAGE, UNIFORM, Buffer
from ...gpu.commands import CommandList
from ...gpu.pipelines import COMPUTE, ComputePipelineConfig

_GROUP = Group(
    "env_readback",
    Slot("cube", "texture", view_dimension="cube", visibility=COMPUTE),
    Slot("cube_sampler", "sampler", visibility=COMPUTE),  # nearest min/mag/mip
    Slot("out", "storage", "array<vec4<f32>>", visibility=COMPUTE),
    Slot("params", "uniform", "ReadParams", visibility=COMPUTE),
)
ShaderLayout("env_readback", _GROUP, includes=())


def read_cube(device, texture, mip: int = 0) -> np.ndarray:
    """(6, S, S, 4) float32 texels of one mip of a cube ``Texture`` (faces +X, -X, +Y, -Y, +Z, -Z).

    Samples with a nearest sampler at each texel-centre direction, so it returns exactly the
    stored values *as the cube sampler sees them* (a mis-oriented face would show up here).
    """
    size = max(1, texture.width >> mip)
    pipe = device.pipelines.get(ComputePipelineConfig(shader="env_readback.wgsl", entry="read_cube",
                                                      groups=(_GROUP.layout(),), label="env.read_cube"))
    out = Buffer(device, 6 * size * size * 16, STORAGE, label="env readback")
    params = Buffer.from_array(device, np.array([mip, size, 0, 0], dtype=np.uint32), usage=UNIFORM,
                               label="env readback params")
    bg = _GROUP.bind(device, {"cube": texture.view("cube"), "cube_sampler": device.samplers.nearest_clamp,
                              "out": out, "params": params}, label=f"read cube {texture.label!r}")
    commands = CommandList(device, f"read cube {texture.label!r}")
    with commands.compute_pass("env readback") as cp:
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
    commands.submit()
    data = out.read(np.float32).reshape(6, size, size, 4).copy()
    out.destroy()
    params.destroy()
    return data
