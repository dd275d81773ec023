"""Reading a cube texture back to numpy by sampling it (works where cube copies do not: wgpu's GL)."""

from __future__ import annotations

import numpy as np

from ...gpu.buffer import STORAGE, UNIFORM, Buffer
from ...gpu.pipelines import COMPUTE, Binding, ComputePipelineConfig

_GROUP = (
    Binding(0, "texture", COMPUTE, view_dimension="cube"),
    Binding(1, "sampler", COMPUTE),
    Binding(2, "storage", COMPUTE),
    Binding(3, "uniform", COMPUTE),
)


def read_cube(device, texture, mip: int = 0) -> np.ndarray:
    """(6, S, S, 4) float32 texels of one mip of a cube ``Texture`` (faces +X, -X, +Y, -Y, +Z, -Z).

    Samples with a nearest sampler at each texel-centre direction, so it returns exactly the
    stored values *as the cube sampler sees them* (a mis-oriented face would show up here).
    """
    size = max(1, texture.width >> mip)
    pipe = device.pipelines.get(ComputePipelineConfig(shader="env_readback.wgsl", entry="read_cube", groups=(_GROUP,), label="env.read_cube"))
    out = Buffer(device, 6 * size * size * 16, STORAGE, label="env readback")
    params = Buffer.from_array(device, np.array([mip, size, 0, 0], dtype=np.uint32), usage=UNIFORM, label="env readback params")
    with device.guard(f"read cube {texture.label!r}"):
        bg = device.wgpu.create_bind_group(layout=device.pipelines.bind_group_layout(_GROUP), entries=[
            {"binding": 0, "resource": texture.view("cube")},
            {"binding": 1, "resource": device.samplers.get("clamp-to-edge", "clamp-to-edge", "nearest", "nearest", "nearest")},
            {"binding": 2, "resource": out.binding()},
            {"binding": 3, "resource": params.binding()},
        ])
        enc = device.wgpu.create_command_encoder(label="env readback")
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
        cp.end()
        device.wgpu.queue.submit([enc.finish()])
    data = out.read(np.float32).reshape(6, size, size, 4).copy()
    out.destroy()
    params.destroy()
    return data
