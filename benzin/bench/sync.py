"""A GPU sync shared by benzin and the peer: copy one pixel of a texture to a mappable buffer and wait.

Only wgpu is imported here, so the pygfx subprocess uses the very same code path as benzin.
"""

from __future__ import annotations

import wgpu


class PixelSync:
    """``sync(gpu_texture)``: blocks until every submission before it has finished on the GPU."""

    def __init__(self, device):
        self.device = device  # a raw GPUDevice
        self.buffer = device.create_buffer(label="bench pixel sync", size=256,
                                           usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)

    def __call__(self, texture) -> bytes:
        enc = self.device.create_command_encoder(label="bench pixel sync")
        enc.copy_texture_to_buffer({"texture": texture, "mip_level": 0, "origin": (0, 0, 0)},
                                   {"buffer": self.buffer, "offset": 0, "bytes_per_row": 256, "rows_per_image": 1},
                                   (1, 1, 1))
        self.device.queue.submit([enc.finish()])
        self.buffer.map_sync(wgpu.MapMode.READ)
        data = bytes(self.buffer.read_mapped(0, 16))
        self.buffer.unmap()
        return data
