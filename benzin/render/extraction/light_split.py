"""Moving lights on the GPU: a PointLightArray's new float64 positions uploaded as they are (24 bytes a
light, no packing), split into the light records' hi/lo pair by one compute dispatch
(wgsl/light_positions_split.wgsl, bit for bit ``light_records.pack_positions``).

``LightBuffer`` uses it when only an array's positions changed (the every-frame case of a million
moving lights): half the bytes of repacking its 48-byte records and none of the CPU's splitting.
The dispatch is submitted at once, after the writes it reads, so the frame's passes see the records
it wrote (queue order). It runs outside the frame's pass graph, like the light buffer's uploads.
"""

from __future__ import annotations

import numpy as np

from ...gpu.bindings import Group, ShaderLayout, Slot
from ...gpu.buffer import STORAGE, UNIFORM, Buffer, grow_buffer
from ...gpu.commands import CommandList
from ...gpu.pipelines import COMPUTE, ComputePipelineConfig

WORKGROUP = 256
MAX_GROUPS = 65_535  # per dispatch dimension
_GROUP = Group(
    "light_split",
    Slot("records", "storage", "array<u32>", visibility=COMPUTE),  # the light buffer, 12 words a light
    Slot("positions", "read-only-storage", "array<u32>", visibility=COMPUTE),  # float64 x, y, z a light
    Slot("params", "uniform", "SplitParams", visibility=COMPUTE),
)
_LAYOUT = ShaderLayout("light_positions_split", _GROUP, includes=())
_CONFIG = ComputePipelineConfig(shader="light_positions_split.wgsl", entry="split_positions",
                                groups=(_GROUP.layout(),), label="lights.split_positions")


class PositionSplitter:
    """Uploads float64 positions and splits them into a range of the light buffer's records."""

    def __init__(self, device):
        self.device = device
        self.positions = None
        self.params = None
        self._group = None  # (key, bind group)

    def split(self, lights: Buffer, first: int, positions: np.ndarray) -> int:
        """Records ``first ...`` of ``lights`` get ``positions`` ((n, 3) float64, within float32's range);
        returns the bytes uploaded."""
        data = np.ascontiguousarray(positions, np.float64)
        n = len(data)
        if n == 0:
            return 0
        dev = self.device
        self.positions = grow_buffer(self.positions, dev, data.nbytes, STORAGE, "light positions (float64)")
        if self.params is None:
            self.params = Buffer(dev, 16, UNIFORM, "light split params")
        groups = -(-n // WORKGROUP)
        gx, gy = min(groups, MAX_GROUPS), -(-groups // MAX_GROUPS)
        self.positions.write(data)
        self.params.write(np.array([first, n, gx * WORKGROUP, 0], np.uint32))
        key = (lights.uid, self.positions.uid)
        if self._group is None or self._group[0] != key:
            self._group = (key, _GROUP.bind(dev, {"records": lights, "positions": self.positions,
                                                  "params": self.params}, label="light split"))
        commands = CommandList(dev, "light split")
        with commands.compute_pass("lights.split_positions") as cp:
            cp.set_pipeline(dev.pipelines.get(_CONFIG))
            cp.set_bind_group(0, self._group[1])
            cp.dispatch_workgroups(gx, gy, 1)
        commands.submit()
        return data.nbytes + 16

    def release(self):
        for b in (self.positions, self.params):
            if b is not None:
                b.destroy()
        self.positions = self.params = None
        self._group = None
