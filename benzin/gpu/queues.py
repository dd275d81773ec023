"""Logical queues and fences over wgpu's single queue (the thesis's copy/compute/graphics queues).

WebGPU exposes one queue per device, so ``copy``, ``compute`` and ``graphics`` are *logical* queues:
they share the hardware queue (submission order already serialises them, so cross-queue waits are
no-ops) but each has its own monotonic fence, so code written against "wait until the copy queue
reached N" keeps its meaning.

A fence value is made real with a tiny submission: it copies 4 bytes holding the value into a small
MAP_READ buffer and starts ``map_async`` on it. wgpu resolves a map only once every submission that
touched the buffer has finished on the GPU, and the GPU finishes submissions in order, so "the map of
value N resolved" means "everything submitted before value N is done". ``queue.on_submitted_work_done``
would be the obvious tool but is broken in wgpu-py 0.32.
"""

from __future__ import annotations

import collections
import struct
import time

import wgpu

from ..errors import GpuError


class _FenceSlot:
    """One staging pair: a COPY_SRC buffer the value is written into, a MAP_READ buffer it lands in."""

    __slots__ = ("src", "dst", "value", "promise")

    def __init__(self, device):
        raw = device.wgpu
        self.src = raw.create_buffer(label="fence-src", size=4,
                                     usage=wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST)
        self.dst = raw.create_buffer(label="fence-dst", size=4,
                                     usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
        self.value = 0
        self.promise = None

    def resolved(self) -> bool:
        return self.promise is not None and self.promise._state != "pending"


class Fence:
    """A monotonic counter the GPU advances as it finishes the work submitted before each value."""

    def __init__(self, device, name: str):
        self.device = device
        self.name = name
        self._signalled = 0  # last value handed out
        self._completed = 0  # highest value known finished
        self._pending: collections.deque[_FenceSlot] = collections.deque()  # in signal order
        self._free: list[_FenceSlot] = []

    # --- signalling ----------------------------------------------------------------------------
    def _fence_commands(self):
        """Next value and the command buffer that makes it observable (submitted by the caller)."""
        enc = self.device.wgpu.create_command_encoder(label=f"fence {self.name}")
        slot = self._record(enc)
        return slot, enc.finish()

    def _record(self, encoder):
        """Next value, its copy recorded at the end of ``encoder`` (the caller submits it, then arms)."""
        if not self._free:
            # Retire what finished first (non-blocking): a renderer dropped without close() never waits,
            # and its slots would pile up on this device-wide fence, 2 buffers per frame, for ever.
            # (Only when no slot is free: a poll per frame otherwise.)
            self.completed_value()
        slot = self._free.pop() if self._free else _FenceSlot(self.device)
        self._signalled += 1
        slot.value = self._signalled
        slot.promise = None
        # write_buffer's data is staged and copied at the start of the next submit, before its
        # command buffers; the copy then lands the value in the mappable buffer.
        self.device.queue.write_buffer(slot.src, 0, struct.pack("<I", slot.value))
        encoder.copy_buffer_to_buffer(slot.src, 0, slot.dst, 0, 4)
        return slot

    def _abort(self, slot: _FenceSlot):
        # The submit failed: hand the value back so no one waits for a map that never starts.
        if slot.value == self._signalled:
            self._signalled -= 1
        self._free.append(slot)

    def _arm(self, slot: _FenceSlot):
        # map_async must come after the submit that used the buffer (wgpu refuses to submit work
        # touching a buffer with a pending map). "READ_NOSYNC": wgpu-py's plain READ first submits an
        # empty command buffer (a workaround for wgpu-native#305), and on lavapipe a submit blocks
        # until the previous submission finished -- signal() would then wait for the GPU itself.
        # The read-back value check in _retire catches the stale data that workaround is about.
        slot.promise = slot.dst.map_async("READ_NOSYNC")
        self._pending.append(slot)

    def signal(self) -> int:
        """Mark everything submitted so far; returns the value that ``wait`` can wait for."""
        with self.device.guard(f"fence {self.name} signal"):
            slot, cb = self._fence_commands()
            try:
                self.device.wgpu.queue.submit([cb])
            except BaseException:
                self._abort(slot)
                raise
            self._arm(slot)
        return slot.value

    @property
    def signalled_value(self) -> int:
        return self._signalled

    # --- observing -----------------------------------------------------------------------------
    def _retire(self, slot: _FenceSlot):
        # Read the value back: a mismatch would mean the map resolved before the copy ran.
        data = bytes(slot.dst.read_mapped(0, 4))
        slot.dst.unmap()
        got = struct.unpack("<I", data)[0]
        if got != slot.value:
            raise GpuError(f"fence {self.name}: GPU wrote {got}, expected {slot.value}")
        self._completed = max(self._completed, slot.value)
        slot.promise = None
        self._free.append(slot)

    def _collect(self):
        # Only a resolved *prefix* counts: completion is in order, so stop at the first pending slot.
        while self._pending and self._pending[0].resolved():
            slot = self._pending.popleft()
            slot.promise.sync_wait()  # raises if the map failed (device lost)
            self._retire(slot)

    def completed_value(self) -> int:
        """Highest value the GPU has finished; never blocks, never decreases."""
        self.device.wgpu._poll(False)
        self._collect()
        return self._completed

    def wait(self, value: int, timeout: float | None = None) -> None:
        """Block until the GPU finished all work submitted before ``value`` was signalled."""
        if value <= self._completed:
            return
        if value > self._signalled:
            raise GpuError(f"fence {self.name}: waiting for {value}, but only "
                           f"{self._signalled} was signalled (would hang)")
        deadline = None if timeout is None else time.perf_counter() + timeout
        with self.device.guard(f"fence {self.name} wait {value}"):
            while self._completed < value:
                slot = self._pending[0]
                if deadline is None:
                    slot.promise.sync_wait()
                else:
                    while not slot.resolved():
                        if time.perf_counter() > deadline:
                            raise GpuError(f"fence {self.name}: value {value} not reached within {timeout}s")
                        self.device.wgpu._poll(False)
                        time.sleep(0.0005)
                    slot.promise.sync_wait()
                self._pending.popleft()
                self._retire(slot)

    def __repr__(self):
        return f"<Fence {self.name} signalled={self._signalled} completed={self._completed}>"


class Queue:
    """A logical queue: submits to the device's one wgpu queue and signals its own fence."""

    def __init__(self, device, name: str):
        self.device = device
        self.name = name
        self.fence = Fence(device, name)
        self.submit_count = 0

    @property
    def wgpu(self):
        return self.device.wgpu.queue

    def submit(self, command_buffers) -> int:
        """Submit command buffers; returns the fence value that marks their completion."""
        if not isinstance(command_buffers, (list, tuple)):
            command_buffers = [command_buffers]
        with self.device.guard(f"{self.name} queue submit"):
            slot, fence_cb = self.fence._fence_commands()
            try:
                # The fence copy rides in the same submission, after the caller's work.
                self.device.wgpu.queue.submit([*command_buffers, fence_cb])
            except BaseException:
                self.fence._abort(slot)
                raise
            self.fence._arm(slot)
        self.submit_count += 1
        return slot.value

    def submit_encoder(self, encoder) -> int:
        """Finish ``encoder`` with the fence copy recorded at its end and submit it: one command
        buffer, where ``submit`` adds a second one (an encoder and a finish more per frame)."""
        with self.device.guard(f"{self.name} queue submit"):
            slot = self.fence._record(encoder)
            try:
                self.device.queue.submit([encoder.finish()])
            except BaseException:
                self.fence._abort(slot)
                raise
            self.fence._arm(slot)
        self.submit_count += 1
        return slot.value

    def write_buffer(self, buffer, offset, data):
        with self.device.guard(f"{self.name} queue write_buffer"):
            self.device.wgpu.queue.write_buffer(buffer, offset, data)

    def wait_for(self, other: "Queue", value: int) -> None:
        """GPU-side wait for another logical queue's fence value.

        All logical queues share one in-order hardware queue, so anything submitted after ``value``
        already runs after it: nothing to do. Kept so callers state their dependencies explicitly.
        """
        if value > other.fence.signalled_value:
            raise GpuError(f"{self.name} waits for {other.name}={value}, which was never signalled")

    def wait_idle(self) -> None:
        self.fence.wait(self.fence.signal())

    def __repr__(self):
        return f"<Queue {self.name} {self.fence!r}>"


class Queues:
    """The device's three logical queues."""

    NAMES = ("graphics", "compute", "copy")

    def __init__(self, device):
        self.device = device
        self.graphics = Queue(device, "graphics")
        self.compute = Queue(device, "compute")
        self.copy = Queue(device, "copy")

    def __iter__(self):
        return iter((self.graphics, self.compute, self.copy))

    def wait_idle(self) -> None:
        """Block until the GPU has finished everything submitted on any logical queue."""
        # One hardware queue: a fresh value on one fence covers all earlier submissions ...
        self.graphics.wait_idle()
        # ... so the other fences' pending maps are resolved too; collect them.
        for q in (self.compute, self.copy):
            if q.fence.signalled_value:
                q.fence.wait(q.fence.signalled_value)


class FramesInFlight:
    """Caps how far the CPU may run ahead of the GPU (the thesis's N frames in flight).

    ``begin_frame()`` for frame k waits for the fence of frame k-count, so while the CPU records a
    frame at most ``count - 1`` earlier frames are still on the GPU; ``slot`` (0..count-1) picks the
    per-frame copy of ring resources that is safe to overwrite.
    """

    def __init__(self, queue: Queue, count: int = 3):
        if count < 1:
            raise GpuError(f"frames in flight must be >= 1, got {count}")
        self.queue = queue
        self.count = count
        self.frame_index = 0  # frames begun
        self._values = [0] * count  # fence value of the frame last recorded in each slot
        self._in_frame = False
        self._begin_value = 0
        self.waits = 0  # how often begin_frame had to block (statistics, tests)

    @property
    def slot(self) -> int:
        return self.frame_index % self.count

    def begin_frame(self) -> int:
        """Start a frame; blocks only if the frame ``count`` back is still running. Returns the slot."""
        if self._in_frame:
            raise GpuError("begin_frame called twice without end_frame")
        value = self._values[self.slot]
        if value and self.queue.fence.completed_value() < value:
            self.waits += 1
            self.queue.fence.wait(value)
        self._in_frame = True
        self._begin_value = self.queue.fence.signalled_value
        return self.slot

    def end_frame(self) -> int:
        """Finish the frame (after its submits); returns its fence value.

        Every ``Queue.submit`` already signals the fence, so the frame's last submit marks the whole
        frame; a separate signal submission is made only for a frame that submitted nothing. (An
        extra submit is not free: on lavapipe a submit blocks until the previous one has finished.)
        """
        if not self._in_frame:
            raise GpuError("end_frame called without begin_frame")
        fence = self.queue.fence
        value = fence.signalled_value if fence.signalled_value > self._begin_value else fence.signal()
        self._values[self.slot] = value
        self.frame_index += 1
        self._in_frame = False
        return value

    def frames_ahead(self) -> int:
        """Frames ended whose GPU work has not finished yet."""
        done = self.queue.fence.completed_value()
        return sum(1 for v in self._values if v > done)

    def wait_all(self) -> None:
        last = max(self._values)
        if last:
            self.queue.fence.wait(last)
