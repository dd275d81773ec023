"""Reading textures back to numpy: the one copy-to-buffer path (Texture.read, swap chains, screenshots,
the renderer's frames).

``read_texture`` is the blocking read of one texture (its own submit and wait). ``ReadbackRing`` is
the frame path: copies recorded into the frame's own encoder, a ring of mappable staging buffers,
``map_async`` after the submit, so the GPU renders frames N+1..N+depth while Python reads frame N
(``Renderer.render_async`` / ``render_many``, and the read-ahead of ``render().read()`` loops). Either way
the copy goes through a buffer whose rows are padded to WebGPU's 256-byte ``bytes_per_row`` rule; the
padding is stripped on the CPU, so any width works. Depth formats copy their depth aspect (on GL, which
cannot copy depth to buffers, ``read_texture`` loads it with a compute shader: depth_readback.py).
"""

from __future__ import annotations

import numpy as np
import wgpu

from ..errors import GpuError
from .depth_readback import depth_copies_unsupported, read_depth_by_compute
from .formats import format_info, is_depth, mip_size


def read_texture(device, texture, layer: int = 0, mip: int = 0) -> np.ndarray:
    """One mip of one layer of a ``GPUTexture`` as (H, W[, C]) numpy (blocks until the GPU is done)."""
    fmt = str(texture.format)
    if is_depth(fmt) and depth_copies_unsupported(device):  # GL: no depth-to-buffer copies
        return read_depth_by_compute(device, texture, layer, mip)
    bpp, dtype, channels = format_info(fmt)
    w, h = mip_size(int(texture.size[0]), int(texture.size[1]), mip)
    row = w * bpp
    padded = (row + 255) // 256 * 256
    dev = device.wgpu
    with device.guard(f"read texture {getattr(texture, 'label', '')!r}"):
        staging = dev.create_buffer(size=padded * h, usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)
        enc = dev.create_command_encoder(label="read texture")
        src = {"texture": texture, "mip_level": mip, "origin": (0, 0, layer)}
        if is_depth(fmt):
            src["aspect"] = "depth-only"
        enc.copy_texture_to_buffer(src, {"buffer": staging, "offset": 0, "bytes_per_row": padded, "rows_per_image": h},
                                   (w, h, 1))
        dev.queue.submit([enc.finish()])
        staging.map_sync(wgpu.MapMode.READ)
        raw = np.frombuffer(staging.read_mapped(copy=True), dtype=np.uint8)
        staging.unmap()
        staging.destroy()
    out = np.ascontiguousarray(raw.reshape(h, padded)[:, :row]).view(dtype)
    return out.reshape(h, w) if channels == 1 else out.reshape(h, w, channels)


def read_rgba8(device, texture) -> np.ndarray:
    """(H, W, 4) uint8 RGBA of an 8-bit colour ``GPUTexture`` (BGRA surfaces are reordered)."""
    fmt = str(texture.format)
    if not fmt.startswith(("bgra8", "rgba8")):
        raise GpuError(f"reading RGBA8 pixels needs an 8-bit colour texture, this one is {fmt}")
    px = read_texture(device, texture)
    return np.ascontiguousarray(px[..., [2, 1, 0, 3]] if fmt.startswith("bgra") else px)


# --- the read-back ring: frames read back without stalling -------------------------------------------
def _texture_facts(tex):
    """(raw GPUTexture, format, width, height) of a benzin Texture or a GPUTexture."""
    raw = getattr(tex, "wgpu", tex)
    return raw, str(raw.format), int(raw.size[0]), int(raw.size[1])


class _Slot:
    __slots__ = ("buffer", "size", "promise", "ticket")

    def __init__(self):
        self.buffer, self.size, self.promise, self.ticket = None, 0, None, None


class ReadbackTicket:
    """One frame's read-back: ``result()`` -> {name: numpy array}, ``ready()`` (never blocks).

    Arrays are (H, W, C) (or (H, W) for one channel) in the texture's own dtype, rows top first;
    depth formats give their depth aspect (float32 for depth32float).
    """

    __slots__ = ("ring", "seq", "layout", "slot", "data", "armed")

    def __init__(self, ring, seq, layout, slot):
        self.ring, self.seq, self.layout, self.slot = ring, seq, layout, slot
        self.data = None  # filled when the slot is drained (result() or the ring needing the slot)
        self.armed = False

    def ready(self) -> bool:
        if self.data is not None:
            return True
        self.ring.device.wgpu._poll(False)
        p = self.slot.promise
        return p is not None and p._state != "pending"

    def result(self) -> dict:
        if self.data is None:
            self.ring._drain(self)
        return self.data


def _copy_out(buffer, layout) -> dict:
    total = sum(lay[7] * lay[5] for lay in layout)
    mapped = np.frombuffer(buffer.read_mapped(0, max(total, 4), copy=False), np.uint8)
    out = {}
    for name, _raw, _fmt, off, w, h, row, padded, dtype, channels in layout:
        block = mapped[off:off + padded * h].reshape(h, padded)
        px = (block if row == padded else block[:, :row]).copy().view(dtype)
        out[name] = px.reshape(h, w) if channels == 1 else px.reshape(h, w, channels)
    return out


class ReadbackRing:
    """A ring of ``depth`` mappable staging buffers, one per frame in flight.

    ``record(encoder, {name: texture})`` records the copies into the caller's encoder (the frame's
    own, so no extra submit) and returns a ``ReadbackTicket``; after the caller submitted that
    encoder, ``arm(ticket)`` starts ``map_async``. The GPU keeps rendering the next frames while
    Python reads an earlier one; a ring with every slot in flight first drains the oldest into its
    ticket (a copy, so a held ticket never blocks the ring). All textures of a frame share one buffer
    (256-byte aligned rows and offsets), so a frame costs one map whatever it reads.
    """

    def __init__(self, device, depth: int = 3, label: str = "readback"):
        if depth < 1:
            raise GpuError(f"read-back ring depth must be >= 1, got {depth}")
        self.device = device
        self.label = label
        self._free = [_Slot() for _ in range(depth)]
        self._busy: list[_Slot] = []  # in record order
        self._seq = 0
        self.waits = 0  # how often a ticket's map had not resolved when its data was needed

    @property
    def depth(self) -> int:
        return len(self._free) + len(self._busy)

    def record(self, encoder, textures: dict) -> ReadbackTicket:
        layout, offset = [], 0
        for name, tex in textures.items():
            raw, fmt, w, h = _texture_facts(tex)
            bpp, dtype, channels = format_info(fmt)
            if fmt == "depth24plus":
                raise GpuError(f"read-back of {name!r}: depth24plus has no copyable depth aspect")
            row = w * bpp
            padded = (row + 255) // 256 * 256
            layout.append((name, raw, fmt, offset, w, h, row, padded, dtype, channels))
            offset += padded * h
        if not self._free:
            self._drain(self._busy[0].ticket)
        slot = self._free.pop()
        if slot.size < offset:
            if slot.buffer is not None:
                slot.buffer.destroy()
            with self.device.guard(f"{self.label} staging buffer"):
                slot.buffer = self.device.wgpu.create_buffer(
                    label=self.label, size=max(offset, 256),
                    usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)
            slot.size = max(offset, 256)
        with self.device.guard(f"{self.label}: copy {', '.join(textures)}"):
            for name, raw, fmt, off, w, h, row, padded, dtype, channels in layout:
                src = {"texture": raw, "mip_level": 0, "origin": (0, 0, 0)}
                if is_depth(fmt):
                    src["aspect"] = "depth-only"
                encoder.copy_texture_to_buffer(src, {"buffer": slot.buffer, "offset": off, "bytes_per_row": padded,
                                                     "rows_per_image": h}, (w, h, 1))
        self._seq += 1
        ticket = slot.ticket = ReadbackTicket(self, self._seq, layout, slot)
        self._busy.append(slot)
        return ticket

    def arm(self, ticket: ReadbackTicket) -> None:
        """Start the map (after the submit of the encoder ``record`` wrote into)."""
        total = sum(lay[7] * lay[5] for lay in ticket.layout)
        with self.device.guard(f"{self.label} map"):
            # READ_NOSYNC: wgpu-py's READ would first submit an empty command buffer (a workaround
            # for data written through a mapping, wgpu-native#305, not for GPU copies like these).
            ticket.slot.promise = ticket.slot.buffer.map_async("READ_NOSYNC", 0, max(total, 4))
        ticket.armed = True

    def abandon(self, ticket: ReadbackTicket) -> None:
        """The encoder holding the copies was never submitted: give the slot back."""
        slot = ticket.slot
        if slot in self._busy and not ticket.armed:
            self._busy.remove(slot)
            slot.ticket = None
            self._free.append(slot)
            ticket.data = {}

    def _drain(self, ticket: ReadbackTicket) -> None:
        """Wait for ``ticket``'s map (and every older one: they resolve in order), copy out, free."""
        if ticket.data is not None:
            return
        if not ticket.armed:
            raise GpuError(f"{self.label}: result of a frame that was not submitted (arm() was not called)")
        slot = ticket.slot
        with self.device.guard(f"{self.label} read"):
            if slot.promise._state == "pending":
                self.waits += 1
            slot.promise.sync_wait()
            out = _copy_out(slot.buffer, ticket.layout)  # copies: the mapped range is gone after unmap
            slot.buffer.unmap()
        slot.promise = None
        slot.ticket = None
        self._busy.remove(slot)
        self._free.append(slot)
        ticket.data = out

    def destroy(self) -> None:
        for t in [s.ticket for s in self._busy]:
            try:
                if t.armed:
                    self._drain(t)
            except Exception:  # noqa: BLE001  (closing: a lost device must not stop the cleanup)
                pass
        for s in self._free + self._busy:
            if s.buffer is not None:
                s.buffer.destroy()
        self._free, self._busy = [], []


class LevelsReadback:
    """Every mip of every layer of some textures, copied in the caller's encoder and mapped after its
    submit (``arm``), read when ``ready()`` without a stall: ``result()`` -> {name: [mip arrays of
    shape (layers, H, W, C)]}. What caches of GPU-built data (environment cubes) write to disk."""

    def __init__(self, device, encoder, textures: dict, label: str = "levels readback"):
        self.device, self.label, self.layout, self.promise = device, label, [], None
        offset = 0
        for name, tex in textures.items():
            raw, fmt, w0, h0 = _texture_facts(tex)
            bpp, dtype, channels = format_info(fmt)
            layers = int(raw.size[2])
            for mip in range(int(raw.mip_level_count)):
                w, h = mip_size(w0, h0, mip)
                row = w * bpp
                padded = (row + 255) // 256 * 256
                self.layout.append((name, raw, mip, layers, offset, w, h, row, padded, dtype, channels))
                offset += padded * h * layers
        self.size = max(offset, 4)
        with device.guard(f"{label}: copies"):
            self.buffer = device.wgpu.create_buffer(label=label, size=self.size,
                                                    usage=wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.MAP_READ)
            for _name, raw, mip, layers, off, w, h, _row, padded, _dt, _ch in self.layout:
                encoder.copy_texture_to_buffer(
                    {"texture": raw, "mip_level": mip, "origin": (0, 0, 0)},
                    {"buffer": self.buffer, "offset": off, "bytes_per_row": padded, "rows_per_image": h},
                    (w, h, layers))

    def arm(self):
        with self.device.guard(f"{self.label}: map"):
            self.promise = self.buffer.map_async("READ_NOSYNC", 0, self.size)  # GPU copies: see ReadbackRing.arm

    def ready(self) -> bool:
        self.device.wgpu._poll(False)
        return self.promise is not None and self.promise._state != "pending"

    def result(self) -> dict:
        with self.device.guard(f"{self.label}: read"):
            self.promise.sync_wait()
            out = _copy_levels(self.buffer, self.size, self.layout)
            self.buffer.unmap()
            self.buffer.destroy()
        return out


def _copy_levels(buffer, size, layout) -> dict:
    mapped = np.frombuffer(buffer.read_mapped(0, size, copy=False), np.uint8)
    out = {}
    for name, _raw, _mip, layers, off, w, h, row, padded, dtype, channels in layout:
        block = mapped[off:off + padded * h * layers].reshape(layers, h, padded)[:, :, :row]
        out.setdefault(name, []).append(block.copy().view(dtype).reshape(layers, h, w, channels))
    return out
