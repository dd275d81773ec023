"""GPU buffers made from numpy arrays, with upload and readback.

``Buffer`` adds identity (``uid`` for cache keys), a label for error messages and numpy in/out;
``buffer.wgpu`` is the raw ``GPUBuffer`` for everything else.
"""

from __future__ import annotations

import itertools

import numpy as np
import wgpu

from ..errors import GpuError
from .layout import WgslStruct

_ids = itertools.count(1)

STORAGE = wgpu.BufferUsage.STORAGE
UNIFORM = wgpu.BufferUsage.UNIFORM
COPY_DST = wgpu.BufferUsage.COPY_DST
COPY_SRC = wgpu.BufferUsage.COPY_SRC
INDEX = wgpu.BufferUsage.INDEX
VERTEX = wgpu.BufferUsage.VERTEX
INDIRECT = wgpu.BufferUsage.INDIRECT


def _align4(n: int) -> int:
    return (n + 3) // 4 * 4


class Buffer:
    """A GPU buffer. Sizes are rounded up to 4 bytes (WebGPU's copy granularity)."""

    def __init__(self, device, size: int, usage, label: str = "buffer"):
        if size <= 0:
            raise GpuError(f"buffer {label!r}: size must be positive, got {size}")
        limit = device.limits.get("max-buffer-size", 1 << 28)
        if size > limit:
            raise GpuError(f"buffer {label!r}: {size} bytes exceeds the device limit of {limit}")
        self.device = device
        self.label = label
        self.size = _align4(int(size))
        self.usage = usage | COPY_DST | COPY_SRC
        self.uid = next(_ids)
        with device.guard(f"create buffer {label!r}"):
            self.wgpu = device.wgpu.create_buffer(label=label, size=self.size, usage=self.usage)

    @classmethod
    def from_array(cls, device, array, usage=STORAGE, label: str = "buffer", min_size: int = 0) -> Buffer:
        """A buffer holding ``array``'s bytes (C order)."""
        data = np.ascontiguousarray(array)
        buf = cls(device, max(data.nbytes, min_size, 4), usage, label)
        if data.nbytes:
            buf.write(data)
        return buf

    @classmethod
    def from_structured(cls, device, records, usage=STORAGE, label: str = "buffer", struct: WgslStruct | None = None):
        """A buffer of structs laid out by WGSL rules; returns (buffer, struct)."""
        records = np.asarray(records)
        struct = struct or WgslStruct.from_dtype(label.replace(" ", "_").title().replace("_", ""), records.dtype)
        packed = records if records.dtype == struct.dtype else struct.pack(records)
        return cls.from_array(device, packed, usage, label), struct

    def write(self, array, offset: int = 0):
        """Upload ``array`` at byte ``offset`` (through the queue's staging; ordered before the next submit)."""
        data = np.ascontiguousarray(array)
        nbytes = data.nbytes
        if offset % 4 or offset < 0:
            raise GpuError(f"buffer {self.label!r}: write offset {offset} must be a non-negative multiple of 4")
        if offset + nbytes > self.size:
            raise GpuError(f"buffer {self.label!r}: write of {nbytes} bytes "
                           f"at {offset} overflows its {self.size} bytes")
        if nbytes % 4:
            data = np.frombuffer(data.tobytes() + b"\0" * (4 - nbytes % 4), dtype=np.uint8)
        with self.device.guard(f"write buffer {self.label!r}"):
            self.device.queue.write_buffer(self.wgpu, offset, data)

    def read(self, dtype=np.uint8, offset: int = 0, size: int | None = None) -> np.ndarray:
        """Read back (blocking: waits for all submitted work) as a numpy array of ``dtype``."""
        size = self.size - offset if size is None else size
        with self.device.guard(f"read buffer {self.label!r}"):
            data = self.device.wgpu.queue.read_buffer(self.wgpu, offset, size)
        return np.frombuffer(bytes(data), dtype=dtype)

    def binding(self, offset: int = 0, size: int | None = None) -> dict:
        """The ``resource`` dict of a bind group entry."""
        return {"buffer": self.wgpu, "offset": offset, "size": self.size - offset if size is None else size}

    def destroy(self):
        self.wgpu.destroy()

    def __repr__(self):
        return f"<Buffer {self.label!r} {self.size} B>"


def grow_buffer(buffer: Buffer | None, device, nbytes: int, usage, label: str) -> Buffer:
    """Return ``buffer`` if it holds ``nbytes``, else a new one of at least 1.5x the size."""
    if buffer is not None and buffer.size >= nbytes:
        return buffer
    old = buffer.size if buffer is not None else 0
    if buffer is not None:
        buffer.destroy()
    return Buffer(device, max(nbytes, int(old * 1.5), 256), usage, label)
